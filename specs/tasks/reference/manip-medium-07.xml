<root BTCPP_format="4" main_tree_to_execute="RedCubeToBinOrZone">
  <BehaviorTree ID="RedCubeToBinOrZone">
    <Sequence>
      <Pick object="red_small"/>
      <Fallback>
        <Sequence>
          <IsBinFull bin="bin_red"/>
          <Place object="red_small" target="zone_a"/>
        </Sequence>
        <Place object="red_small" target="bin_red"/>
      </Fallback>
    </Sequence>
  </BehaviorTree>
</root>

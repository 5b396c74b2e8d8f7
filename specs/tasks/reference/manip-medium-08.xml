<root BTCPP_format="4" main_tree_to_execute="UncoverThenBin">
  <BehaviorTree ID="UncoverThenBin">
    <Sequence>
      <Fallback>
        <IsObjectVisible object="yellow_small"/>
        <Sequence>
          <Pick object="green_medium"/>
          <Place object="green_medium" target="zone_a"/>
        </Sequence>
      </Fallback>
      <Pick object="yellow_small"/>
      <Place object="yellow_small" target="bin_yellow"/>
    </Sequence>
  </BehaviorTree>
</root>

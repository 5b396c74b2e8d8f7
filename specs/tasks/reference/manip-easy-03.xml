<root BTCPP_format="4" main_tree_to_execute="YellowCubeToZoneA">
  <BehaviorTree ID="YellowCubeToZoneA">
    <Sequence>
      <Pick object="yellow_small"/>
      <Place object="yellow_small" target="zone_a"/>
    </Sequence>
  </BehaviorTree>
</root>

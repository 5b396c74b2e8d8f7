<root BTCPP_format="4" main_tree_to_execute="TowerInZoneB">
  <BehaviorTree ID="TowerInZoneB">
    <Sequence>
      <Pick object="yellow_large"/>
      <Place object="yellow_large" target="zone_b"/>
      <Pick object="green_medium"/>
      <Stack object="green_medium" on="yellow_large"/>
      <Pick object="red_small"/>
      <Stack object="red_small" on="green_medium"/>
      <MoveArmTo pose="home"/>
    </Sequence>
  </BehaviorTree>
</root>

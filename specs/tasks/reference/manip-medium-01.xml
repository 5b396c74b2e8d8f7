<root BTCPP_format="4" main_tree_to_execute="BuildTower">
  <BehaviorTree ID="BuildTower">
    <Sequence>
      <Pick object="green_medium"/>
      <Stack object="green_medium" on="red_large"/>
      <Pick object="yellow_small"/>
      <Stack object="yellow_small" on="green_medium"/>
      <MoveArmTo pose="home"/>
    </Sequence>
  </BehaviorTree>
</root>

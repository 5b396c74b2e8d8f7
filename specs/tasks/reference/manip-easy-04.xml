<root BTCPP_format="4" main_tree_to_execute="RedCubeToSpot2">
  <BehaviorTree ID="RedCubeToSpot2">
    <Sequence>
      <Pick object="red_large"/>
      <Place object="red_large" target="spot_2"/>
      <MoveArmTo pose="home"/>
    </Sequence>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="HoldGreenCubeAtReady">
  <BehaviorTree ID="HoldGreenCubeAtReady">
    <Sequence>
      <Pick object="green_small"/>
      <MoveArmTo pose="ready"/>
    </Sequence>
  </BehaviorTree>
</root>

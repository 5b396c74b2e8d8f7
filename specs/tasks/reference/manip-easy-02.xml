<root BTCPP_format="4" main_tree_to_execute="DropBlueCubeInBlueBin">
  <BehaviorTree ID="DropBlueCubeInBlueBin">
    <Sequence>
      <Pick object="blue_large"/>
      <MoveArmTo pose="bin_blue"/>
      <OpenGripper/>
    </Sequence>
  </BehaviorTree>
</root>

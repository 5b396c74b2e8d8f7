<root BTCPP_format="4" main_tree_to_execute="FindTheGreenCube">
  <BehaviorTree ID="FindTheGreenCube">
    <Sequence>
      <DetectObject color="green" object="{cube}"/>
      <Pick object="{cube}"/>
      <Place object="{cube}" target="bin_green"/>
      <MoveArmTo pose="ready"/>
    </Sequence>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="SortThenStack">
  <BehaviorTree ID="SortThenStack">
    <Sequence>
      <Repeat num_cycles="2">
        <Sequence>
          <DetectObject color="red" object="{cube}"/>
          <Pick object="{cube}"/>
          <Place object="{cube}" target="bin_red"/>
        </Sequence>
      </Repeat>
      <Repeat num_cycles="2">
        <Sequence>
          <DetectObject color="blue" object="{cube}"/>
          <Pick object="{cube}"/>
          <Place object="{cube}" target="bin_blue"/>
        </Sequence>
      </Repeat>
      <Pick object="green_medium"/>
      <Stack object="green_medium" on="yellow_large"/>
      <MoveArmTo pose="home"/>
    </Sequence>
  </BehaviorTree>
</root>

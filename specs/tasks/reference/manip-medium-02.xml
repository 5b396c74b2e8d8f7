<root BTCPP_format="4" main_tree_to_execute="SortByColour">
  <BehaviorTree ID="SortByColour">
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
    </Sequence>
  </BehaviorTree>
</root>

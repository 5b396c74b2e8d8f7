<root BTCPP_format="4" main_tree_to_execute="SortBySize">
  <BehaviorTree ID="SortBySize">
    <Sequence>
      <Repeat num_cycles="2">
        <Sequence>
          <DetectObject size="small" object="{cube}"/>
          <Pick object="{cube}"/>
          <Place object="{cube}" target="bin_green"/>
        </Sequence>
      </Repeat>
      <Repeat num_cycles="2">
        <Sequence>
          <DetectObject size="large" object="{cube}"/>
          <Pick object="{cube}"/>
          <Place object="{cube}" target="bin_yellow"/>
        </Sequence>
      </Repeat>
    </Sequence>
  </BehaviorTree>
</root>

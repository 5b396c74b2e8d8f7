<root BTCPP_format="4" main_tree_to_execute="RedOnBlueUnlessDone">
  <BehaviorTree ID="RedOnBlueUnlessDone">
    <Fallback>
      <IsObjectOn object="red_small" target="blue_large"/>
      <Sequence>
        <Pick object="red_small"/>
        <Stack object="red_small" on="blue_large"/>
      </Sequence>
    </Fallback>
  </BehaviorTree>
</root>

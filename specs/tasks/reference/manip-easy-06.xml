<root BTCPP_format="4" main_tree_to_execute="RedOnBlue">
  <BehaviorTree ID="RedOnBlue">
    <Sequence>
      <Pick object="red_small"/>
      <Stack object="red_small" on="blue_large"/>
    </Sequence>
  </BehaviorTree>
</root>

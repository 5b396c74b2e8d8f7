<root BTCPP_format="4" main_tree_to_execute="PutRedInBin">
  <BehaviorTree ID="PutRedInBin">
    <Sequence>
      <Pick object="red_small"/>
      <Place object="red_small" target="bin_red"/>
    </Sequence>
  </BehaviorTree>
</root>

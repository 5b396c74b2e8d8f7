<root BTCPP_format="4" main_tree_to_execute="PutRedInBinDespiteSlips">
  <BehaviorTree ID="PutRedInBinDespiteSlips">
    <Sequence>
      <RetryUntilSuccessful num_attempts="3">
        <Pick object="red_small"/>
      </RetryUntilSuccessful>
      <Place object="red_small" target="bin_red"/>
    </Sequence>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="StackIfBaseSeen">
  <BehaviorTree ID="StackIfBaseSeen">
    <Fallback>
      <Sequence>
        <RetryUntilSuccessful num_attempts="3">
          <IsObjectVisible object="blue_large"/>
        </RetryUntilSuccessful>
        <Pick object="yellow_small"/>
        <Stack object="yellow_small" on="blue_large"/>
      </Sequence>
      <AlwaysSuccess/>
    </Fallback>
  </BehaviorTree>
</root>

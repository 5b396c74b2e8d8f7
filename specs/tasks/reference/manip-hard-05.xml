<root BTCPP_format="4" main_tree_to_execute="SwapTopTwo">
  <BehaviorTree ID="SwapTopTwo">
    <Sequence>
      <RetryUntilSuccessful num_attempts="3">
        <Pick object="yellow_small"/>
      </RetryUntilSuccessful>
      <Place object="yellow_small" target="spot_4"/>
      <RetryUntilSuccessful num_attempts="3">
        <Pick object="green_medium"/>
      </RetryUntilSuccessful>
      <Place object="green_medium" target="spot_8"/>
      <RetryUntilSuccessful num_attempts="3">
        <Pick object="yellow_small"/>
      </RetryUntilSuccessful>
      <Stack object="yellow_small" on="red_large"/>
      <RetryUntilSuccessful num_attempts="3">
        <Pick object="green_medium"/>
      </RetryUntilSuccessful>
      <Stack object="green_medium" on="yellow_small"/>
    </Sequence>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="RedCubeToBinWithFallback">
  <BehaviorTree ID="RedCubeToBinWithFallback">
    <Fallback>
      <Sequence>
        <RetryUntilSuccessful num_attempts="3">
          <Pick object="red_small"/>
        </RetryUntilSuccessful>
        <Place object="red_small" target="bin_red"/>
      </Sequence>
      <Sequence>
        <RetryUntilSuccessful num_attempts="3">
          <Pick object="red_large"/>
        </RetryUntilSuccessful>
        <Place object="red_large" target="bin_red"/>
      </Sequence>
    </Fallback>
  </BehaviorTree>
</root>

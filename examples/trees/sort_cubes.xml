<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <BehaviorTree ID="SortRedCubes">
    <Sequence>
      <MoveArmTo pose="home"/>
      <KeepRunningUntilFailure>
        <Sequence name="next_red_cube">
          <DetectObject color="red" object="{cube}"/>
          <RetryUntilSuccessful num_attempts="3">
            <Pick object="{cube}"/>
          </RetryUntilSuccessful>
          <Place object="{cube}" target="red_bin"/>
        </Sequence>
      </KeepRunningUntilFailure>
    </Sequence>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="FillYellowBin">
  <BehaviorTree ID="FillYellowBin">
    <Sequence>
      <!-- each round: done if the bin is full, else put one more cube in and go round again -->
      <RetryUntilSuccessful num_attempts="5">
        <Fallback>
          <IsBinFull bin="bin_yellow"/>
          <ForceFailure>
            <Sequence>
              <DetectObject object="{cube}"/>
              <Pick object="{cube}"/>
              <Place object="{cube}" target="bin_yellow"/>
            </Sequence>
          </ForceFailure>
        </Fallback>
      </RetryUntilSuccessful>
      <MoveArmTo pose="home"/>
    </Sequence>
  </BehaviorTree>
</root>

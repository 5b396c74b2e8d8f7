<root BTCPP_format="4" main_tree_to_execute="PatrolUntilBoxFound">
  <BehaviorTree ID="PatrolUntilBoxFound">
    <RetryUntilSuccessful num_attempts="6">
      <Sequence>
        <RoundRobin wrap_around="true">
          <MoveTo location="shelf_a"/>
          <MoveTo location="aisle_west"/>
          <MoveTo location="shelf_b"/>
        </RoundRobin>
        <DetectObject object="box_1" location="{box_location}"/>
      </Sequence>
    </RetryUntilSuccessful>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="LoadingWithStuckHandling">
  <BehaviorTree ID="LoadingWithStuckHandling">
    <RecoveryNode number_of_retries="3">
      <MoveTo location="loading"/>
      <Fallback>
        <Sequence>
          <IsStuck/>
          <MoveTo location="door_a_west"/>
        </Sequence>
        <Wait wait_duration="1.0"/>
      </Fallback>
    </RecoveryNode>
  </BehaviorTree>
</root>

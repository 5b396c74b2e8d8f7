<root BTCPP_format="4" main_tree_to_execute="KitchenWithRecoveries">
  <BehaviorTree ID="KitchenWithRecoveries">
    <RecoveryNode number_of_retries="5">
      <MoveTo location="kitchen"/>
      <RoundRobin wrap_around="true">
        <ClearEntireCostmap/>
        <Spin spin_dist="1.57"/>
        <BackUp backup_dist="0.3" backup_speed="0.1"/>
        <Wait wait_duration="1.0"/>
      </RoundRobin>
    </RecoveryNode>
  </BehaviorTree>
</root>

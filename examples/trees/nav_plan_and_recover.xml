<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="NavigateWithRecovery">
  <BehaviorTree ID="NavigateWithRecovery">
    <Sequence>
      <Fallback name="battery_ok">
        <Inverter>
          <IsBatteryLow min_battery="0.25"/>
        </Inverter>
        <Sequence name="recharge">
          <GoToDock/>
          <Charge/>
        </Sequence>
      </Fallback>
      <RecoveryNode number_of_retries="3" name="navigate">
        <PipelineSequence>
          <RateController hz="1.0">
            <ComputePathToPose goal="shelf_a" path="{path}" planner_id="Dijkstra"/>
          </RateController>
          <FollowPath path="{path}"/>
        </PipelineSequence>
        <SubTree ID="Recoveries"/>
      </RecoveryNode>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Recoveries">
    <RoundRobin>
      <ClearEntireCostmap/>
      <Spin spin_dist="1.57"/>
      <Wait wait_duration="2.0"/>
      <BackUp backup_dist="0.3" backup_speed="0.1"/>
    </RoundRobin>
  </BehaviorTree>
</root>

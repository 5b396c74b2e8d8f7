<root BTCPP_format="4" main_tree_to_execute="ReplanAroundBlockage">
  <BehaviorTree ID="ReplanAroundBlockage">
    <RecoveryNode number_of_retries="2">
      <Sequence>
        <ComputePathToPose goal="loading" path="{path}" planner_id="Dijkstra"/>
        <FollowPath path="{path}"/>
      </Sequence>
      <ClearEntireCostmap/>
    </RecoveryNode>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="ReplanningTwoLegs">
  <BehaviorTree ID="ReplanningTwoLegs">
    <Sequence>
      <PipelineSequence>
        <RateController hz="1.0">
          <ComputePathToPose goal="kitchen" path="{path}"/>
        </RateController>
        <FollowPath path="{path}"/>
      </PipelineSequence>
      <PipelineSequence>
        <RateController hz="1.0">
          <ComputePathToPose goal="meeting" path="{path}"/>
        </RateController>
        <FollowPath path="{path}"/>
      </PipelineSequence>
    </Sequence>
  </BehaviorTree>
</root>

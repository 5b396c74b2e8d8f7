<root BTCPP_format="4" main_tree_to_execute="StagingLoadingPacking">
  <BehaviorTree ID="StagingLoadingPacking">
    <Sequence>
      <MoveTo location="loading"/>
      <MoveTo location="packing"/>
    </Sequence>
  </BehaviorTree>
</root>

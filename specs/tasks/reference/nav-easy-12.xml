<root BTCPP_format="4" main_tree_to_execute="HomeViaOpenPlan">
  <BehaviorTree ID="HomeViaOpenPlan">
    <Sequence>
      <MoveTo location="open_plan"/>
      <GoToDock/>
    </Sequence>
  </BehaviorTree>
</root>

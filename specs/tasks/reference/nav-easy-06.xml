<root BTCPP_format="4" main_tree_to_execute="DockAndCharge">
  <BehaviorTree ID="DockAndCharge">
    <Sequence>
      <GoToDock/>
      <Charge/>
    </Sequence>
  </BehaviorTree>
</root>

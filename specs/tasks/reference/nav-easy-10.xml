<root BTCPP_format="4" main_tree_to_execute="KitchenToDock">
  <BehaviorTree ID="KitchenToDock">
    <GoToDock/>
  </BehaviorTree>
</root>

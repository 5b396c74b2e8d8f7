<root BTCPP_format="4" main_tree_to_execute="KitchenAndBack">
  <BehaviorTree ID="KitchenAndBack">
    <Sequence>
      <MoveTo location="kitchen"/>
      <MoveTo location="reception"/>
    </Sequence>
  </BehaviorTree>
</root>

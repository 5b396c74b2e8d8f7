<root BTCPP_format="4" main_tree_to_execute="KitchenAroundBlockedHall">
  <BehaviorTree ID="KitchenAroundBlockedHall">
    <Fallback>
      <MoveTo location="kitchen"/>
      <Sequence>
        <MoveTo location="open_plan"/>
        <MoveTo location="kitchen"/>
      </Sequence>
    </Fallback>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="WestStockCheck">
  <BehaviorTree ID="WestStockCheck">
    <Sequence>
      <MoveTo location="shelf_a"/>
      <MoveTo location="shelf_b"/>
      <GoToDock/>
    </Sequence>
  </BehaviorTree>
</root>

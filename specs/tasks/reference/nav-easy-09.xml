<root BTCPP_format="4" main_tree_to_execute="EastShelfInspection">
  <BehaviorTree ID="EastShelfInspection">
    <Sequence>
      <MoveTo location="shelf_c"/>
      <MoveTo location="shelf_d"/>
      <MoveTo location="loading"/>
    </Sequence>
  </BehaviorTree>
</root>

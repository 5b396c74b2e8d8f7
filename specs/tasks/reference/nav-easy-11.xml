<root BTCPP_format="4" main_tree_to_execute="WestAislePatrol">
  <BehaviorTree ID="WestAislePatrol">
    <Repeat num_cycles="2">
      <Sequence>
        <MoveTo location="aisle_west"/>
        <MoveTo location="shelf_b"/>
      </Sequence>
    </Repeat>
  </BehaviorTree>
</root>

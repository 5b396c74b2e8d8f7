<root BTCPP_format="4" main_tree_to_execute="HallwayPatrol">
  <BehaviorTree ID="HallwayPatrol">
    <Sequence>
      <MoveTo location="hall_west"/>
      <MoveTo location="hall_east_end"/>
      <MoveTo location="hall_west"/>
    </Sequence>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="InspectionRound">
  <BehaviorTree ID="InspectionRound">
    <Sequence>
      <MoveTo location="room_101"/>
      <MoveTo location="meeting"/>
      <MoveTo location="kitchen"/>
    </Sequence>
  </BehaviorTree>
</root>

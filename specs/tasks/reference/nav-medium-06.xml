<root BTCPP_format="4" main_tree_to_execute="LeaveMeetingRoom">
  <BehaviorTree ID="LeaveMeetingRoom">
    <Fallback>
      <Sequence>
        <Fallback>
          <IsDoorOpen door="door_meeting"/>
          <OpenDoor door="door_meeting"/>
        </Fallback>
        <MoveTo location="reception"/>
      </Sequence>
      <MoveTo location="reception"/>
    </Fallback>
  </BehaviorTree>
</root>

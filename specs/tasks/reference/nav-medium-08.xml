<root BTCPP_format="4" main_tree_to_execute="DeliverSkipLockedRoom">
  <BehaviorTree ID="DeliverSkipLockedRoom">
    <Sequence>
      <Fallback>
        <Sequence>
          <IsDoorOpen door="door_101"/>
          <MoveTo location="room_101"/>
        </Sequence>
        <AlwaysSuccess/>
      </Fallback>
      <MoveTo location="meeting"/>
    </Sequence>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="ShelvesThenHomeThroughDoorA">
  <BehaviorTree ID="ShelvesThenHomeThroughDoorA">
    <Sequence>
      <MoveTo location="shelf_d"/>
      <MoveTo location="shelf_c"/>
      <Fallback>
        <Sequence>
          <MoveTo location="door_a_east"/>
          <Fallback>
            <IsDoorOpen door="door_a"/>
            <OpenDoor door="door_a"/>
          </Fallback>
          <GoToDock/>
        </Sequence>
        <GoToDock/>
      </Fallback>
    </Sequence>
  </BehaviorTree>
</root>

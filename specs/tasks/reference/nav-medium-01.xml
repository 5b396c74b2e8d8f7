<root BTCPP_format="4" main_tree_to_execute="ToPackingViaDoorA">
  <BehaviorTree ID="ToPackingViaDoorA">
    <Fallback>
      <Sequence>
        <MoveTo location="door_a_west"/>
        <Fallback>
          <IsDoorOpen door="door_a"/>
          <OpenDoor door="door_a"/>
        </Fallback>
        <MoveTo location="packing"/>
      </Sequence>
      <MoveTo location="packing"/>
    </Fallback>
  </BehaviorTree>
</root>

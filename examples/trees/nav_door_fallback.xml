<?xml version="1.0" encoding="UTF-8"?>
<!-- Drive to the packing station through door A, or around by the east corridor. -->
<root BTCPP_format="4" main_tree_to_execute="DeliverToPacking">
  <BehaviorTree ID="DeliverToPacking">
    <Sequence name="deliver">
      <Fallback name="pass_door_a">
        <IsDoorOpen door="door_a"/>
        <RetryUntilSuccessful num_attempts="2">
          <OpenDoor door="door_a"/>
        </RetryUntilSuccessful>
        <MoveTo name="east_detour" location="east_corridor"/>
      </Fallback>
      <MoveTo location="packing"/>
    </Sequence>
  </BehaviorTree>
</root>

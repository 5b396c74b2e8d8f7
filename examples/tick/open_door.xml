<root BTCPP_format="4" main_tree_to_execute="GoToKitchen">
  <BehaviorTree ID="GoToKitchen">
    <Sequence>
      <Fallback>
        <IsDoorOpen name="door_open" door="front"/>
        <RetryUntilSuccessful num_attempts="2">
          <OpenDoor name="open_door" door="front"/>
        </RetryUntilSuccessful>
      </Fallback>
      <MoveTo name="go" location="kitchen"/>
    </Sequence>
  </BehaviorTree>
</root>

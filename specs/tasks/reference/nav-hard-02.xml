<root BTCPP_format="4" main_tree_to_execute="ChargeIfNeededThenPacking">
  <BehaviorTree ID="ChargeIfNeededThenPacking">
    <Sequence>
      <Fallback>
        <Inverter>
          <IsBatteryLow min_battery="0.5"/>
        </Inverter>
        <Sequence>
          <GoToDock/>
          <Charge/>
        </Sequence>
      </Fallback>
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
    </Sequence>
  </BehaviorTree>
</root>

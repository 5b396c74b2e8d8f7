<root BTCPP_format="4" main_tree_to_execute="PatrolWithBatteryWatch">
  <BehaviorTree ID="PatrolWithBatteryWatch">
    <Fallback>
      <ReactiveSequence>
        <Inverter>
          <IsBatteryLow min_battery="0.6"/>
        </Inverter>
        <Sequence>
          <MoveTo location="shelf_a"/>
          <MoveTo location="shelf_b"/>
          <MoveTo location="staging"/>
        </Sequence>
      </ReactiveSequence>
      <Sequence>
        <GoToDock/>
        <Charge/>
      </Sequence>
    </Fallback>
  </BehaviorTree>
</root>

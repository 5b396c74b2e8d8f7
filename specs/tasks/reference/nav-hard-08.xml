<root BTCPP_format="4" main_tree_to_execute="DeliverWithMidRouteCharge">
  <BehaviorTree ID="DeliverWithMidRouteCharge">
    <Sequence>
      <MoveTo location="shelf_a"/>
      <Fallback>
        <Inverter>
          <IsBatteryLow min_battery="0.5"/>
        </Inverter>
        <Sequence>
          <GoToDock/>
          <Charge/>
        </Sequence>
      </Fallback>
      <MoveTo location="packing"/>
    </Sequence>
  </BehaviorTree>
</root>

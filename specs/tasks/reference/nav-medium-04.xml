<root BTCPP_format="4" main_tree_to_execute="LoadingUnlessBatteryLow">
  <BehaviorTree ID="LoadingUnlessBatteryLow">
    <Fallback>
      <Sequence>
        <IsBatteryLow min_battery="0.25"/>
        <GoToDock/>
        <Charge/>
      </Sequence>
      <MoveTo location="loading"/>
    </Fallback>
  </BehaviorTree>
</root>

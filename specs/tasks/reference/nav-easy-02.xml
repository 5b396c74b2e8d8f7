<root BTCPP_format="4" main_tree_to_execute="DockToPacking">
  <BehaviorTree ID="DockToPacking">
    <MoveTo location="packing"/>
  </BehaviorTree>
</root>

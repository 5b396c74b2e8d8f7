<root BTCPP_format="4" main_tree_to_execute="ParcelWithFallbackRoom">
  <BehaviorTree ID="ParcelWithFallbackRoom">
    <Sequence>
      <Fallback>
        <MoveTo location="meeting"/>
        <MoveTo location="room_101"/>
      </Fallback>
      <MoveTo location="reception"/>
    </Sequence>
  </BehaviorTree>
</root>

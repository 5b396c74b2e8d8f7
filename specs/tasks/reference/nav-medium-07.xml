<root BTCPP_format="4" main_tree_to_execute="FindToolbox">
  <BehaviorTree ID="FindToolbox">
    <Fallback>
      <Sequence>
        <MoveTo location="meeting"/>
        <DetectObject object="toolbox" location="{toolbox_at}"/>
      </Sequence>
      <Sequence>
        <MoveTo location="kitchen"/>
        <DetectObject object="toolbox" location="{toolbox_at}"/>
      </Sequence>
      <Sequence>
        <MoveTo location="room_101"/>
        <DetectObject object="toolbox" location="{toolbox_at}"/>
      </Sequence>
    </Fallback>
  </BehaviorTree>
</root>

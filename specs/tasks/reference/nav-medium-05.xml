<root BTCPP_format="4" main_tree_to_execute="FindBoxTwo">
  <BehaviorTree ID="FindBoxTwo">
    <Fallback>
      <Sequence>
        <MoveTo location="shelf_c"/>
        <DetectObject object="box_2" location="{box_location}"/>
      </Sequence>
      <Sequence>
        <MoveTo location="shelf_d"/>
        <DetectObject object="box_2" location="{box_location}"/>
      </Sequence>
    </Fallback>
  </BehaviorTree>
</root>

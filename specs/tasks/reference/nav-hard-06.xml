<root BTCPP_format="4" main_tree_to_execute="FindBoxDespiteMisses">
  <BehaviorTree ID="FindBoxDespiteMisses">
    <Sequence>
      <Fallback>
        <Sequence>
          <MoveTo location="shelf_c"/>
          <RetryUntilSuccessful num_attempts="3">
            <DetectObject object="box_2" location="{box_location}"/>
          </RetryUntilSuccessful>
        </Sequence>
        <Sequence>
          <MoveTo location="shelf_d"/>
          <RetryUntilSuccessful num_attempts="3">
            <DetectObject object="box_2" location="{box_location}"/>
          </RetryUntilSuccessful>
        </Sequence>
      </Fallback>
      <MoveTo location="packing"/>
    </Sequence>
  </BehaviorTree>
</root>

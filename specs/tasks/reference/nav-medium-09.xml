<root BTCPP_format="4" main_tree_to_execute="CheckBoxAtLoading">
  <BehaviorTree ID="CheckBoxAtLoading">
    <Sequence>
      <MoveTo location="loading"/>
      <Fallback>
        <Sequence>
          <IsObjectAt object="box_3" location="loading"/>
          <MoveTo location="packing"/>
        </Sequence>
        <GoToDock/>
      </Fallback>
    </Sequence>
  </BehaviorTree>
</root>

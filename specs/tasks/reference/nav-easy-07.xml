<root BTCPP_format="4" main_tree_to_execute="MorningRound">
  <BehaviorTree ID="MorningRound">
    <Sequence>
      <MoveTo location="reception"/>
      <MoveTo location="open_plan"/>
      <GoToDock/>
    </Sequence>
  </BehaviorTree>
</root>

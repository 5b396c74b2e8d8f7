<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <BehaviorTree ID="StackTower">
    <Sequence>
      <OpenGripper/>
      <Pick object="blue_cube"/>
      <Stack object="blue_cube" on="red_cube"/>
      <Fallback>
        <IsObjectOn object="blue_cube" target="red_cube"/>
        <Sequence name="retry_stack">
          <Pick object="blue_cube"/>
          <Stack object="blue_cube" on="red_cube"/>
        </Sequence>
      </Fallback>
      <MoveArmTo pose="home"/>
    </Sequence>
  </BehaviorTree>
</root>

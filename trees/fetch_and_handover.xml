<?xml version="1.0" encoding="UTF-8"?>
<!-- Fetch and carry: ask whom to serve, fetch the apple from the side table, drive to the
     person and hand it over (compliant arm; let go when the person pulls). -->
<root BTCPP_format="4" main_tree_to_execute="FetchAndHandover">
  <include path="lib/manipulation.xml"/>

  <BehaviorTree ID="FetchAndHandover">
    <Sequence>
      <WaitForInstruction name="ask whom to serve" topic="who" question="whom shall I serve?" answer="{who}"/>
      <ApproachTable name="approach the side table" approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
      <SubTree ID="PickUp" name="pick up the apple" colour="red" held="{apple}" arm="{arm}"/>
      <MoveBaseRelative name="back away from the table" delta="-0.3;0;0"/>
      <Switch2 variable="{who}" case_1="serve alice" case_2="serve bob">
        <MoveBase name="go to alice" goal="0.25;-0.55;-1.5708"/>
        <MoveBase name="go to bob" goal="2.5;1.5;1.5708"/>
        <AlwaysFailure name="nobody by that name"/>
      </Switch2>
      <HandOver name="hand the apple over" held="{apple}"/>
    </Sequence>
  </BehaviorTree>
</root>

<?xml version="1.0" encoding="UTF-8"?>
<!-- RoboCup@Home 2011 final (the seed paper, Sec. VI): grasp the milk, pour it into the cereal
     bowl, dispose of the carton in the trash bin on the floor, fetch a spoon lying in any
     orientation from the side table with a top grasp, put it next to the bowl, ask which door
     to take and leave through it. -->
<root BTCPP_format="4" main_tree_to_execute="Breakfast">
  <include path="lib/manipulation.xml"/>

  <BehaviorTree ID="Breakfast">
    <Sequence>
      <ApproachTable name="approach the breakfast table" approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
      <SubTree ID="PickUp" name="grasp the milk" prefer="tallest" kind="side" held="{milk}" arm="{arm}"/>
      <Sequence name="pour the milk into the bowl">
        <SearchObject scene="{scene}" colour="blue" prefer="largest" object="{bowl}" surface_height_m="{table_m}"/>
        <AlignToObject object="{bowl}" scene="{scene}" arm="{arm}"/>
        <PourInto held="{milk}" container="{bowl}" surface_height_m="{table_m}"/>
      </Sequence>
      <Sequence name="dispose of the carton">
        <MoveBase goal="-0.3;-0.55;-1.5708"/>
        <SearchObject scene="{floor}" colour="green" prefer="largest" object="{bin}" surface_height_m="{floor_m}" support_min_m="-0.05" support_max_m="0.1" tilt_rad="0.8"/>
        <AlignToObject object="{bin}" scene="{floor}" arm="{arm}"/>
        <SetTorso name="shoulder above the bin" lift_m="0.25"/>
        <PutInto held="{milk}" container="{bin}" scene="{floor}" surface_height_m="{floor_m}"/>
        <ArmHome name="arm home before driving on" arm="auto"/>
      </Sequence>
      <Sequence name="fetch the spoon">
        <ApproachTable approach="0;1.05;1.5708" surface_height_m="{side_m}" scene="{scene}"/>
        <SubTree ID="PickUp" kind="top" max_extent_m="0.25" held="{spoon}" arm="{arm}"/>
        <SetTorso name="carry the spoon above the breakfast table's height" lift_m="0.8"/>
        <MoveBase name="back to the middle of the side table, clear of the breakfast table's corner" goal="0;1.0;1.5708"/>
      </Sequence>
      <Sequence name="put the spoon next to the bowl">
        <ApproachTable approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
        <SearchObject scene="{scene}" colour="blue" prefer="largest" object="{bowl}" surface_height_m="{table_m}"/>
        <AlignToObject object="{bowl}" scene="{scene}" arm="{arm}"/>
        <PlaceOnSurface held="{spoon}" surface_height_m="{table_m}" near="{bowl}" offset="-0.10;-0.14;0"/>
      </Sequence>
      <ArmHome arm="auto"/>
      <WaitForInstruction name="ask which door" topic="door" question="which door shall I take?" answer="{door}"/>
      <Sequence name="pass the table">
        <MoveBase goal="0.3;1.05;0"/>
        <MoveBase goal="2.0;1.05;0"/>
      </Sequence>
      <Switch2 variable="{door}" case_1="east" case_2="north">
        <GoThroughDoor name="leave by the east door" door_pose="2.9;0;0" exit_pose="4.3;0;0"/>
        <GoThroughDoor name="leave by the north door" door_pose="2.5;1.9;1.5708" exit_pose="2.5;3.1;1.5708"/>
        <AlwaysFailure name="no such door"/>
      </Switch2>
    </Sequence>
  </BehaviorTree>
</root>

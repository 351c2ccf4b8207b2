<?xml version="1.0" encoding="UTF-8"?>
<!-- Clear a cluttered table: while the table holds an object, pick the tallest one (a box
     standing on another is taller than the one below it, so stacks come down top first; when
     no grasp of it is feasible, because a neighbour stands in front of it, the nearest one),
     throw it into the trash bin on the floor, come back and look again. -->
<root BTCPP_format="4" main_tree_to_execute="ClearTheTable">
  <include path="lib/manipulation.xml"/>

  <BehaviorTree ID="ClearTheTable">
    <Sequence>
      <ApproachTable name="approach the table" approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
      <RetryUntilSuccessful name="until the table is clear" num_attempts="10">
        <Fallback>
          <Inverter name="the table is clear">
            <SearchObject name="look for what is left" scene="{scene}" prefer="tallest" max_extent_m="0.45" object="{next}" surface_height_m="{table_m}"/>
          </Inverter>
          <Sequence name="clear one object">
            <Fallback name="pick up the most graspable object">
              <SubTree ID="PickUp" name="pick up the tallest object" prefer="tallest" held="{held}" arm="{arm}"/>
              <SubTree ID="PickUp" name="pick up the nearest object instead" prefer="closest" held="{held}" arm="{arm}"/>
            </Fallback>
            <Sequence name="throw it into the trash bin">
              <MoveBase goal="-0.3;-0.55;-1.5708"/>
              <SearchObject scene="{floor}" colour="green" prefer="largest" object="{bin}" surface_height_m="{floor_m}" support_min_m="-0.05" support_max_m="0.1" tilt_rad="0.8"/>
              <AlignToObject object="{bin}" scene="{floor}" arm="{arm}"/>
              <SetTorso name="shoulder above the bin" lift_m="0.25"/>
              <PutInto held="{held}" container="{bin}" scene="{floor}" surface_height_m="{floor_m}"/>
            </Sequence>
            <ArmHome arm="auto"/>
            <ApproachTable name="back to the table" approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
            <AlwaysFailure name="look again"/>
          </Sequence>
        </Fallback>
      </RetryUntilSuccessful>
      <ArmHome arm="auto"/>
    </Sequence>
  </BehaviorTree>
</root>

<?xml version="1.0" encoding="UTF-8"?>
<!-- Clear a cluttered table: while the table holds an object, pick the tallest one (a box
     standing on another is taller than the one below it, so stacks come down top first; when
     no grasp of it is feasible, because a neighbour stands in front of it, the nearest one;
     when neither, the nearest one seen from a standpoint 0.25 m to the left of the table's
     approach pose and 5 cm back from it, then as far to the right, each reached with empty
     hands and the arms home from the approach pose: another view separates touching objects
     that looked like one too large to grasp, and another object is nearest) and throw it
     into the trash bin on the floor. Every round
     starts at the table with empty hands: what a failed round still holds goes into the bin
     first, so the next look at the table is from the table, whatever failed before. -->
<root BTCPP_format="4" main_tree_to_execute="ClearTheTable">
  <include path="lib/manipulation.xml"/>
  <BehaviorTree ID="ClearTheTable">
    <Sequence>
      <RetryUntilSuccessful name="until the table is clear" num_attempts="24">
        <Sequence name="one round">
          <Fallback name="empty hands">
            <Inverter name="nothing held">
              <IsHolding arm="auto"/>
            </Inverter>
            <SubTree ID="ThrowIntoTheBin" name="throw away what is still held" held="{held}" arm="{arm}"/>
          </Fallback>
          <ArmHome arm="auto"/>
          <ApproachTable name="approach the table" approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
          <Fallback>
            <Inverter name="the table is clear">
              <SearchObject name="look for what is left" scene="{scene}" prefer="tallest" max_extent_m="0.45" object="{next}" surface_height_m="{table_m}"/>
            </Inverter>
            <Sequence name="clear one object">
              <Fallback name="pick up the most graspable object">
                <SubTree ID="PickUp" name="pick up the tallest object" prefer="tallest" held="{held}" arm="{arm}"/>
                <SubTree ID="PickUp" name="pick up the nearest object instead" prefer="closest" held="{held}" arm="{arm}"/>
                <Sequence name="from a standpoint to the left">
                  <Inverter name="nothing held">
                    <IsHolding arm="auto"/>
                  </Inverter>
                  <ArmHome arm="auto"/>
                  <ApproachTable name="back to the table" approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
                  <MoveBaseRelative name="step left along the table" delta="-0.05;0.25;0"/>
                  <SubTree ID="PickUp" name="pick up the nearest object from the left" prefer="closest" held="{held}" arm="{arm}"/>
                </Sequence>
                <Sequence name="from a standpoint to the right">
                  <Inverter name="nothing held">
                    <IsHolding arm="auto"/>
                  </Inverter>
                  <ArmHome arm="auto"/>
                  <ApproachTable name="back to the table" approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
                  <MoveBaseRelative name="step right along the table" delta="-0.05;-0.25;0"/>
                  <SubTree ID="PickUp" name="pick up the nearest object from the right" prefer="closest" held="{held}" arm="{arm}"/>
                </Sequence>
              </Fallback>
              <SubTree ID="ThrowIntoTheBin" held="{held}" arm="{arm}"/>
              <AlwaysFailure name="look again"/>
            </Sequence>
          </Fallback>
        </Sequence>
      </RetryUntilSuccessful>
      <ArmHome arm="auto"/>
    </Sequence>
  </BehaviorTree>
  <!-- Drive to the trash bin on the floor, find it and drop the held object into it. -->
  <BehaviorTree ID="ThrowIntoTheBin">
    <Sequence name="throw it into the trash bin">
      <MoveBase goal="-0.3;-0.55;-1.5708"/>
      <SearchObject scene="{floor}" colour="green" prefer="largest" object="{bin}" surface_height_m="{floor_m}" support_min_m="-0.05" support_max_m="0.1" tilt_rad="0.8"/>
      <AlignToObject object="{bin}" scene="{floor}" arm="{arm}"/>
      <SetTorso name="shoulder above the bin" lift_m="0.25"/>
      <PutInto held="{held}" container="{bin}" scene="{floor}" surface_height_m="{floor_m}"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <SubTree ID="ThrowIntoTheBin">
      <input_port name="held" type="Held">what the arm holds</input_port>
      <input_port name="arm" type="String">the arm that holds it</input_port>
    </SubTree>
  </TreeNodesModel>
</root>

<?xml version="1.0" encoding="UTF-8"?>
<!-- Clear the table: pick the three objects one by one, nearest first, into the basket. -->
<root BTCPP_format="4" main_tree_to_execute="PickThreeObjects">
  <include path="lib/manipulation.xml"/>
  <BehaviorTree ID="PickThreeObjects">
    <Sequence>
      <ApproachTable name="approach the table" approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
      <Repeat num_cycles="3">
        <Sequence name="clear one object">
          <SubTree ID="PickUp" name="pick up the nearest object" prefer="closest" held="{held}" arm="{arm}"/>
          <SubTree ID="PutIntoContainer" name="put it into the basket" container_colour="brown" held="{held}" arm="{arm}"/>
          <ApproachTable name="back to the middle of the table" approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
        </Sequence>
      </Repeat>
      <ArmHome arm="auto"/>
    </Sequence>
  </BehaviorTree>
</root>

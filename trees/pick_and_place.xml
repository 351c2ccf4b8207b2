<?xml version="1.0" encoding="UTF-8"?>
<!-- Pick the red cup from the table and put it into the blue bowl. -->
<root BTCPP_format="4" main_tree_to_execute="PickAndPlace">
  <include path="lib/manipulation.xml"/>
  <BehaviorTree ID="PickAndPlace">
    <Sequence>
      <ApproachTable name="approach the table" approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
      <SubTree ID="PickUp" name="pick up the red cup" colour="red" held="{held}" arm="{arm}"/>
      <SubTree ID="PutIntoContainer" name="put it into the blue bowl" container_colour="blue" held="{held}" arm="{arm}"/>
      <ArmHome arm="auto"/>
    </Sequence>
  </BehaviorTree>
</root>

<?xml version="1.0" encoding="UTF-8"?>
<!-- One trial of Table II: approach the table, perceive, plan, and grasp the object in front
     with the right arm (perceive again and re-plan after a failed attempt). -->
<root BTCPP_format="4" main_tree_to_execute="GraspRobustness">
  <include path="lib/manipulation.xml"/>
  <BehaviorTree ID="GraspRobustness">
    <Sequence>
      <ApproachTable name="approach the table" approach="0.30;0;0" surface_height_m="{table_m}" scene="{scene}"/>
      <SubTree ID="PickUp" name="grasp the object" prefer="closest" max_extent_m="0.3" arm_choice="right" held="{held}" arm="{arm}"/>
    </Sequence>
  </BehaviorTree>
</root>

<?xml version="1.0" encoding="UTF-8"?>
<!-- Reusable sub-tasks: picking an object up with recovery, putting it into a container,
     placing it, pouring. Included by the task trees. -->
<root BTCPP_format="4">

  <!-- Pick up an object chosen by colour (or `any`) and preference, with the recovery users
       expect: perceive again and re-align after a failed attempt, try the other grasp type,
       then the other arm. -->
  <BehaviorTree ID="PickUp">
    <RetryUntilSuccessful num_attempts="3">
      <Sequence>
        <SearchObject scene="{scene}" colour="{colour}" prefer="{prefer}" max_extent_m="{max_extent_m}" object="{object}" surface_height_m="{surface_height_m}" support_min_m="{support_min_m}" support_max_m="{support_max_m}"/>
        <AlignToObject object="{object}" scene="{scene}" arm="{arm_choice}" chosen_arm="{arm}"/>
        <Fallback>
          <Sequence name="grasp">
            <PlanGrasp scene="{scene}" object="{object}" kind="{kind}" arm="{arm}" grasp="{grasp}"/>
            <ExecuteGrasp grasp="{grasp}" object="{object}" scene="{scene}" surface_height_m="{surface_height_m}" held="{held}" arm="{arm}"/>
          </Sequence>
          <Sequence name="grasp from the top instead">
            <PerceiveScene scene="{scene}" surface_height_m="{surface_height_m}" support_min_m="{support_min_m}" support_max_m="{support_max_m}"/>
            <SelectObject scene="{scene}" colour="{colour}" prefer="{prefer}" max_extent_m="{max_extent_m}" object="{object}"/>
            <PlanGrasp scene="{scene}" object="{object}" kind="top" arm="{arm}" grasp="{grasp}"/>
            <ExecuteGrasp grasp="{grasp}" object="{object}" scene="{scene}" surface_height_m="{surface_height_m}" held="{held}" arm="{arm}"/>
          </Sequence>
          <Sequence name="grasp from the side instead">
            <PerceiveScene scene="{scene}" surface_height_m="{surface_height_m}" support_min_m="{support_min_m}" support_max_m="{support_max_m}"/>
            <SelectObject scene="{scene}" colour="{colour}" prefer="{prefer}" max_extent_m="{max_extent_m}" object="{object}"/>
            <PlanGrasp scene="{scene}" object="{object}" kind="side" arm="{arm_choice}" grasp="{grasp}"/>
            <ExecuteGrasp grasp="{grasp}" object="{object}" scene="{scene}" surface_height_m="{surface_height_m}" held="{held}" arm="{arm}"/>
          </Sequence>
          <Sequence name="grasp with the other arm">
            <ScriptCondition name="any arm may grasp" code="arm_choice == 'auto'"/>
            <IfThenElse>
              <ScriptCondition code="arm == 'right'"/>
              <Script code="other_arm := 'left'"/>
              <Script code="other_arm := 'right'"/>
            </IfThenElse>
            <AlignToObject object="{object}" scene="{scene}" arm="{other_arm}" chosen_arm="{arm}"/>
            <PlanGrasp scene="{scene}" object="{object}" kind="{kind}" arm="{arm}" grasp="{grasp}"/>
            <ExecuteGrasp grasp="{grasp}" object="{object}" scene="{scene}" surface_height_m="{surface_height_m}" held="{held}" arm="{arm}"/>
          </Sequence>
        </Fallback>
      </Sequence>
    </RetryUntilSuccessful>
  </BehaviorTree>

  <!-- Put the held object into the container of the given colour on the current surface. -->
  <BehaviorTree ID="PutIntoContainer">
    <Sequence>
      <SearchObject scene="{scene}" colour="{container_colour}" prefer="largest" object="{container}" surface_height_m="{surface_height_m}"/>
      <AlignToObject object="{container}" scene="{scene}" arm="{arm}"/>
      <PutInto held="{held}" container="{container}" scene="{scene}" surface_height_m="{surface_height_m}"/>
    </Sequence>
  </BehaviorTree>

  <TreeNodesModel>
    <SubTree ID="PickUp">
      <input_port name="colour" type="Colour" default="any">colour of the object, or any</input_port>
      <input_port name="prefer" type="Preference" default="closest">how to choose among matches</input_port>
      <input_port name="max_extent_m" type="double" default="0.16">ignore larger things (containers)</input_port>
      <input_port name="kind" type="GraspKindChoice" default="any">grasp kind to try first</input_port>
      <input_port name="arm_choice" type="ArmChoice" default="auto">arm to use</input_port>
      <input_port name="support_min_m" type="double" default="0.2">lowest support height to look at (tables and shelves by default; -0.05 with 0.1 for the floor)</input_port>
      <input_port name="support_max_m" type="double" default="1.5">highest support height to look at</input_port>
      <output_port name="held" type="Held">what the arm holds afterwards</output_port>
      <output_port name="arm" type="String">the arm used</output_port>
      <output_port name="surface_height_m" type="double">height of the surface</output_port>
    </SubTree>
    <SubTree ID="PutIntoContainer">
      <input_port name="held" type="Held">what the arm holds</input_port>
      <input_port name="arm" type="String">the arm that holds it</input_port>
      <input_port name="container_colour" type="Colour">colour of the container</input_port>
    </SubTree>
  </TreeNodesModel>
</root>

<?xml version="1.0" encoding="UTF-8"?>
<!-- Receive an object: ask what to do, drive up to the person, take what they hold out, and
     put it into the basket on the floor. -->
<root BTCPP_format="4" main_tree_to_execute="ReceiveObject">
  <BehaviorTree ID="ReceiveObject">
    <Sequence>
      <WaitForInstruction name="ask what to do" topic="task" question="what shall I do?" answer="{task}"/>
      <ScriptCondition name="the task is to take the towel" code="task == 'take the towel from bob'"/>
      <MoveBase name="go to bob" goal="0.3;0;0"/>
      <RetryUntilSuccessful num_attempts="2">
        <ReceiveObject name="take the towel" held="{towel}" object="{seen}" chosen_arm="{towel_arm}"/>
      </RetryUntilSuccessful>
      <ArmHome name="hold it close" arm="auto"/>
      <MoveBase name="go to the basket" goal="0.2;-0.85;-1.5708"/>
      <SetTorso name="shoulder low over the basket" lift_m="0"/>
      <SearchObject scene="{floor}" colour="blue" prefer="largest" min_extent_m="0.28" object="{basket}" surface_height_m="{floor_m}" support_min_m="-0.05" support_max_m="0.1" tilt_rad="0.8"/>
      <AlignToObject object="{basket}" scene="{floor}" arm="{towel_arm}"/>
      <PutInto held="{towel}" container="{basket}" scene="{floor}" surface_height_m="{floor_m}"/>
      <ArmHome arm="auto"/>
    </Sequence>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="MoveBaseAndArm">
  <!-- A tree for a robot without a camera (the Python example driver): the body only. -->
  <BehaviorTree ID="MoveBaseAndArm">
    <Sequence>
      <MoveBaseRelative name="drive forward" delta="0.3;0;0"/>
      <SetTorso name="lift the torso" lift_m="0.5"/>
      <LookAt name="look down" pan_rad="0" tilt_rad="0.7"/>
      <ArmHome name="both arms home" arm="auto"/>
      <MoveBaseRelative name="turn left" delta="0;0;0.5"/>
    </Sequence>
  </BehaviorTree>
</root>

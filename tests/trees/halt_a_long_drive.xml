<root BTCPP_format="4" main_tree_to_execute="HaltALongDrive">
  <!-- A 5 m drive (about 8 s at 0.6 m/s) that a Timeout halts after 1 s of the robot's clock:
       the skill's halt sends cmd/stop, and the robot must stand still part-way. -->
  <BehaviorTree ID="HaltALongDrive">
    <Timeout msec="1000">
      <MoveBaseRelative name="drive far" delta="5;0;0"/>
    </Timeout>
  </BehaviorTree>
</root>

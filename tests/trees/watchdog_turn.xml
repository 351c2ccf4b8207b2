<?xml version="1.0"?>
<!-- Turns the base on the spot by 3 rad (3 s at the simulated robot's 1 rad/s): the motion
     tests/watchdog_stops_a_killed_exec.rs kills `mantis exec` in. -->
<root BTCPP_format="4" main_tree_to_execute="Turn">
  <BehaviorTree ID="Turn">
    <MoveBaseRelative delta="0;0;3.0"/>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="SettleWhileLifting">
  <!-- Built-ins, a Rust skill (SetTorso, on the robot driver) and a Python remote leaf
       (Countdown, examples/python_skill/skill.py) in one tree. -->
  <BehaviorTree ID="SettleWhileLifting">
    <Sequence>
      <Script name="how long to settle" code="settle_s := 0.6"/>
      <Parallel success_count="2" failure_count="1">
        <SetTorso name="lift the torso" lift_m="0.4"/>
        <Countdown name="settle" seconds="{settle_s}" label="settle" remaining_s="{left_s}" message="{said}"/>
      </Parallel>
      <ScriptCondition name="settled" code="left_s == 0.0"/>
      <Countdown name="short pause" seconds="0.1" label="pause"/>
    </Sequence>
  </BehaviorTree>
</root>

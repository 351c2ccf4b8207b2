<root BTCPP_format="4" main_tree_to_execute="ServedWait">
  <!-- The execution server's long run: a 30 s wait on the Python remote leaf beside a
       built-in; the tests halt it mid-run. `label` comes from the load's blackboard. -->
  <BehaviorTree ID="ServedWait">
    <Sequence>
      <Script code="started := true"/>
      <Countdown name="served wait" seconds="30" label="{label}" remaining_s="{left_s}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Other">
    <AlwaysFailure/>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="Watched">
  <!-- A short run with sleeps, scripts, a failing condition caught by a Fallback, and a
       blackboard write: what the monitoring and recording tests watch. -->
  <BehaviorTree ID="Watched">
    <Sequence>
      <Script code="n := 0; label := 'watched'"/>
      <Repeat num_cycles="3">
        <Sequence>
          <Sleep msec="40"/>
          <Script code="n += 1"/>
        </Sequence>
      </Repeat>
      <Fallback>
        <ScriptCondition code="n > 5"/>
        <Sleep msec="20"/>
      </Fallback>
      <SetBlackboard value="true" output_key="done"/>
    </Sequence>
  </BehaviorTree>
</root>

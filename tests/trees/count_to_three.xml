<root BTCPP_format="4" main_tree_to_execute="Count">
  <BehaviorTree ID="Count">
    <Sequence>
      <Script code="n := 0; label := 'count'; ratio := 0.25"/>
      <Repeat num_cycles="3">
        <Sequence>
          <Sleep msec="5"/>
          <Script code="n += 1"/>
        </Sequence>
      </Repeat>
      <SetBlackboard value="true" output_key="done"/>
      <ScriptCondition code="n == 3"/>
    </Sequence>
  </BehaviorTree>
</root>

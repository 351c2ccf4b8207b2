<root BTCPP_format="4" main_tree_to_execute="Main">
  <!-- Reads its inputs from the initial blackboard that mantis exec is given. -->
  <BehaviorTree ID="Main">
    <Sequence>
      <Repeat num_cycles="{times}">
        <Script code="count += step"/>
      </Repeat>
      <Script code="label := greeting .. ' ' .. object"/>
    </Sequence>
  </BehaviorTree>
</root>

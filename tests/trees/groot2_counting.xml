<root BTCPP_format="4" main_tree_to_execute="Main">
  <!-- Runs for `cycles` × 40 ms, counting, for a Groot2 client to watch (tests/groot2_live_view.rs). -->
  <BehaviorTree ID="Main">
    <Sequence name="main">
      <Script code="count := 0"/>
      <Repeat num_cycles="{cycles}">
        <SubTree ID="Step" count="{count}"/>
      </Repeat>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Step">
    <Sequence>
      <Sleep name="wait" msec="40"/>
      <Script code="count += 1; doubled := count * 2"/>
    </Sequence>
  </BehaviorTree>
</root>

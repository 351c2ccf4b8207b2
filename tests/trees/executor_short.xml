<root BTCPP_format="4" main_tree_to_execute="ShortRun">
  <!-- The execution server's short run: built-ins only, done in about 0.3 s. -->
  <BehaviorTree ID="ShortRun">
    <Sequence>
      <Script code="count := 0"/>
      <Sleep msec="300"/>
      <Script code="count += 1"/>
    </Sequence>
  </BehaviorTree>
</root>

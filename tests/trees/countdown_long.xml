<root BTCPP_format="4" main_tree_to_execute="LongCountdown">
  <!-- A 60 s wait on the Python remote leaf: the tests halt it or kill its process. -->
  <BehaviorTree ID="LongCountdown">
    <Sequence>
      <AlwaysSuccess/>
      <Countdown name="long wait" seconds="60" label="long wait" remaining_s="{left_s}"/>
    </Sequence>
  </BehaviorTree>
</root>

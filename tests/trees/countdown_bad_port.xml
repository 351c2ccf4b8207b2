<root BTCPP_format="4" main_tree_to_execute="BadCountdown">
  <BehaviorTree ID="BadCountdown">
    <Sequence>
      <Countdown name="misspelt" secs="2"/>
      <Countdown name="not a number" seconds="soon"/>
    </Sequence>
  </BehaviorTree>
</root>

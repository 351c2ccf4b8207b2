<root BTCPP_format="4">
  <!-- A remote leaf (Countdown, announced by examples/python_skill/skill.py) beside a broken
       built-in: with the announced model, the report names the built-in's mistake alone. -->
  <BehaviorTree ID="CountdownBesideABadSleep">
    <Sequence>
      <Countdown seconds="0.1"/>
      <Sleep msecs="100"/>
    </Sequence>
  </BehaviorTree>
</root>

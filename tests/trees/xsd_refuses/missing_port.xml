<root BTCPP_format="4">
  <BehaviorTree ID="MissingPort">
    <Sleep/>
  </BehaviorTree>
</root>

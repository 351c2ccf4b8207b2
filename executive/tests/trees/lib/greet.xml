<root BTCPP_format="4">
  <BehaviorTree ID="Greet">
    <Script code="said := 'hello ' .. who"/>
  </BehaviorTree>
</root>

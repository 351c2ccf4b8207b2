<root BTCPP_format="4">
  <include path="cycle_a.xml"/>
  <BehaviorTree ID="B">
    <AlwaysSuccess/>
  </BehaviorTree>
</root>

<root BTCPP_format="4">
  <include path="cycle_b.xml"/>
  <BehaviorTree ID="A">
    <AlwaysSuccess/>
  </BehaviorTree>
</root>

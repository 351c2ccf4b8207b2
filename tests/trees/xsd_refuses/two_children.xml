<root BTCPP_format="4">
  <BehaviorTree ID="TwoChildren">
    <Inverter>
      <AlwaysSuccess/>
      <AlwaysFailure/>
    </Inverter>
  </BehaviorTree>
</root>

<root BTCPP_format="4">
  <BehaviorTree ID="UnknownNode">
    <Sequence>
      <PickUpTheMoon/>
    </Sequence>
  </BehaviorTree>
</root>

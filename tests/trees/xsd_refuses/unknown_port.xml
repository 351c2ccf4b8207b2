<root BTCPP_format="4">
  <BehaviorTree ID="UnknownPort">
    <Sleep msec="10" msecs="10"/>
  </BehaviorTree>
</root>

<root BTCPP_format="4">
  <!-- Two mistakes the execution server's load must name with file:line:column. -->
  <BehaviorTree ID="Bad">
    <Sequence>
      <Slep msec="100"/>
      <Sleep msecs="100"/>
    </Sequence>
  </BehaviorTree>
</root>

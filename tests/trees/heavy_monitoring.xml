<root BTCPP_format="4" main_tree_to_execute="HeavyMonitoring">
  <!-- Waits 1 s, then writes a 4 KiB string to the blackboard 3000 times in about 3 s: 12 MiB
       of monitoring traffic, more than a frozen peer's socket buffers take in. -->
  <BehaviorTree ID="HeavyMonitoring">
    <Sequence>
      <Script code="writes := 0; text := 'xxxxxxxxxxxxxxxx'"/>
      <Repeat num_cycles="8">
        <Script code="text := text + text"/>
      </Repeat>
      <Sleep msec="1000"/>
      <Repeat num_cycles="3000">
        <Sequence>
          <Script code="shown := text; writes += 1"/>
          <Sleep msec="1"/>
        </Sequence>
      </Repeat>
    </Sequence>
  </BehaviorTree>
</root>

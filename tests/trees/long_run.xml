<root BTCPP_format="4" main_tree_to_execute="Long">
  <!-- Runs for about 3 s in 300 ms steps: for monitors joining mid-run and for killing a
       recording process mid-run. -->
  <BehaviorTree ID="Long">
    <Sequence>
      <Script code="steps := 0"/>
      <Repeat num_cycles="10">
        <Sequence>
          <Sleep msec="300"/>
          <Script code="steps += 1"/>
        </Sequence>
      </Repeat>
    </Sequence>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequense>
      <Timeout msec="soon">
        <Work mesc="10"/>
      </Timeout>
      <Inverter/>
      <Script code="x := 1 +"/>
      <SubTree ID="Pik"/>
      <SubTree ID="Pick" objekt="cup"/>
      <Repeat><Note text="a"/></Repeat>
      <AlwaysSuccess><Note text="b"/></AlwaysSuccess>
    </Sequense>
  </BehaviorTree>
  <BehaviorTree ID="Pick">
    <Note text="{object}"/>
  </BehaviorTree>
  <TreeNodesModel>
    <SubTree ID="Pick">
      <input_port name="object" type="std::string"/>
    </SubTree>
  </TreeNodesModel>
</root>

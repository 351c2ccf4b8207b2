<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="PickAndPlace">
  <BehaviorTree ID="PickAndPlace">
    <Sequence>
      <Script code="attempts := 0; place := 'table_2'"/>
      <RetryUntilSuccessful num_attempts="3">
        <SubTree ID="Pick" object="cup" attempts="{attempts}" grasped="{held}"/>
      </RetryUntilSuccessful>
      <SubTree ID="Place" _autoremap="true"/>
    </Sequence>
  </BehaviorTree>

  <BehaviorTree ID="Pick">
    <Sequence>
      <Script code="attempts += 1"/>
      <Work name="Approach" msec="10"/>
      <ScriptCondition code="attempts &gt;= 2"/>
      <SetBlackboard value="{object}" output_key="grasped"/>
    </Sequence>
  </BehaviorTree>

  <BehaviorTree ID="Place">
    <Sequence>
      <Script code="placed_on := place; _scratch := 1"/>
      <Note text="placed"/>
    </Sequence>
  </BehaviorTree>

  <!-- Description of Node Models (used by Groot) -->
  <TreeNodesModel>
    <Action ID="Note">
      <input_port name="text" type="std::string">recorded</input_port>
    </Action>
    <Action ID="Work">
      <input_port name="msec" default="0" type="unsigned long"/>
      <input_port name="cleanup_msec" default="0" type="unsigned long"/>
      <input_port name="result" default="SUCCESS" type="BT::NodeStatus"/>
    </Action>
    <SubTree ID="Pick">
      <input_port name="object" type="std::string"/>
      <inout_port name="attempts" type="int"/>
      <output_port name="grasped" type="std::string"/>
      <input_port name="speed" default="0.2" type="double">arm speed</input_port>
    </SubTree>
  </TreeNodesModel>
</root>

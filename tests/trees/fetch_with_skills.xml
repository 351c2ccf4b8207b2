<root BTCPP_format="4" main_tree_to_execute="Fetch">
  <BehaviorTree ID="Fetch">
    <Sequence>
      <ApproachTable table="table_1"/>
      <Fallback>
        <GraspObject name="side_grasp" object="cup"/>
        <GraspObject name="top_grasp" object="cup"/>
      </Fallback>
      <Script code="fetched := 'cup'"/>
    </Sequence>
  </BehaviorTree>
</root>

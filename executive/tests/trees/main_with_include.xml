<root BTCPP_format="4" main_tree_to_execute="Main">
  <include path="lib/greet.xml"/>
  <BehaviorTree ID="Main">
    <Sequence>
      <SubTree ID="Greet" who="world" said="{greeting}"/>
    </Sequence>
  </BehaviorTree>
</root>

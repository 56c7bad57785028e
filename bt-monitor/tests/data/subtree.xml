<root BTCPP_format="4" main_tree_to_execute="M">
  <BehaviorTree ID="M">
    <Fallback>
      <C name="c"/>
      <Sequence>
        <A name="a1"/>
        <SubTree ID="S"/>
      </Sequence>
    </Fallback>
  </BehaviorTree>
  <BehaviorTree ID="S">
    <A name="a2"/>
  </BehaviorTree>
</root>

<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <C/>
      <A name="first"/>
      <SubTree ID="Inner"/>
      <SubTree ID="Inner" name="again"/>
      <A name="A"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Inner">
    <Sequence name="inner steps">
      <A/>
      <SubTree ID="Leaf"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Leaf">
    <C name="deep"/>
  </BehaviorTree>
</root>

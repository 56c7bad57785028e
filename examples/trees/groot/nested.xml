<?xml version="1.0" encoding="UTF-8"?>
<!-- SubTrees inside SubTrees, for the Groot2 monitor check (.ci/groot_check.py). -->
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <SubTree ID="Fetch"/>
      <Script code="x := 1"/>
      <SubTree ID="Check" name="final check"/>
      <AlwaysSuccess/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Fetch">
    <Fallback>
      <SubTree ID="Check"/>
      <AlwaysSuccess/>
    </Fallback>
  </BehaviorTree>
  <BehaviorTree ID="Check">
    <ForceFailure>
      <AlwaysSuccess/>
    </ForceFailure>
  </BehaviorTree>
</root>

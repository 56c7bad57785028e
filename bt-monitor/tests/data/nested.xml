<?xml version="1.0" encoding="UTF-8"?>
<!-- SubTrees inside SubTrees, for the Groot2 monitor check (.ci/groot_check.py): each
     instance has entries of its own (a literal port, a script's), one is remapped. -->
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <SubTree ID="Fetch"/>
      <Script code="x := 1"/>
      <SubTree ID="Check" name="final check" level="{x}"/>
      <AlwaysSuccess/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Fetch">
    <Fallback>
      <SubTree ID="Check" target="cup"/>
      <AlwaysSuccess/>
    </Fallback>
  </BehaviorTree>
  <BehaviorTree ID="Check">
    <ForceFailure>
      <Script code="seen := 'checked'"/>
    </ForceFailure>
  </BehaviorTree>
</root>

<?xml version="1.0"?>
<!-- A BehaviorTree.CPP 3 / Groot1 file: no BTCPP_format, v3's names. -->
<root main_tree_to_execute="StackRed">
  <BehaviorTree ID="StackRed">
    <SequenceStar name="stack red">
      <RetryUntilSuccesful num_attempts="3">
        <Action ID="Grasp" target_object="red cube"/>
      </RetryUntilSuccesful>
      <Parallel success_threshold="1" failure_threshold="1">
        <Condition ID="Grasped" target_object="red cube"/>
        <Action ID="Place" target_object="red cube" relative_object="yellow cube" offset="0;0;0.06" angle="0"/>
      </Parallel>
    </SequenceStar>
  </BehaviorTree>
</root>

<?xml version="1.0" encoding="UTF-8"?>
<!-- cubes_and_bowl's reference solution inside BT.CPP's own nodes: a Script run once
     (RunOnce) that names the first cube on the blackboard, a Grasp whose target_object port
     reads it, an IfThenElse over a ScriptCondition and an _onFailure counter.
     The README shows it simulated in the task's physics world. -->
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence>
      <RunOnce then_skip="true">
        <Script code="attempts := 0; first := &apos;green cube&apos;"/>
      </RunOnce>
      <IfThenElse>
        <ScriptCondition code="attempts &lt; 3"/>
        <ReactiveSequence _onFailure="attempts += 1">
          <ReactiveFallback>
            <InContainer target_object="green cube" relative_object="bowl"/>
            <ReactiveSequence>
              <ReactiveFallback>
                <Grasped target_object="green cube"/>
                <ReactiveSequence>
                  <ReactiveFallback>
                    <RobotNear target_object="green cube"/>
                    <MoveTo target_object="green cube" offset="-0.5;0.0" angle="0.0"/>
                  </ReactiveFallback>
                  <Grasp target_object="{first}"/>
                </ReactiveSequence>
              </ReactiveFallback>
              <ReactiveFallback>
                <RobotNear target_object="bowl"/>
                <MoveTo target_object="bowl" offset="-0.5;0.0" angle="0.0"/>
              </ReactiveFallback>
              <PlaceIn target_object="green cube" relative_object="bowl"/>
            </ReactiveSequence>
          </ReactiveFallback>
          <ReactiveFallback>
            <AtPos target_object="red cube" relative_object="yellow cube" offset="0.0;0.0;0.06" angle="0.0"/>
            <ReactiveSequence>
              <ReactiveFallback>
                <Grasped target_object="red cube"/>
                <ReactiveSequence>
                  <ReactiveFallback>
                    <RobotNear target_object="red cube"/>
                    <MoveTo target_object="red cube" offset="-0.5;0.0" angle="0.0"/>
                  </ReactiveFallback>
                  <Grasp target_object="red cube"/>
                </ReactiveSequence>
              </ReactiveFallback>
              <ReactiveFallback>
                <RobotNear target_object="yellow cube"/>
                <MoveTo target_object="yellow cube" offset="-0.5;0.0" angle="0.0"/>
              </ReactiveFallback>
              <Place target_object="red cube" relative_object="yellow cube" offset="0.0;0.0;0.06" angle="0.0"/>
            </ReactiveSequence>
          </ReactiveFallback>
          <ReactiveFallback>
            <AtPos target_object="blue cube" relative_object="red cube" offset="0.0;0.0;0.06" angle="0.0"/>
            <ReactiveSequence>
              <ReactiveFallback>
                <Grasped target_object="blue cube"/>
                <ReactiveSequence>
                  <ReactiveFallback>
                    <RobotNear target_object="blue cube"/>
                    <MoveTo target_object="blue cube" offset="-0.5;0.0" angle="0.0"/>
                  </ReactiveFallback>
                  <Grasp target_object="blue cube"/>
                </ReactiveSequence>
              </ReactiveFallback>
              <ReactiveFallback>
                <RobotNear target_object="red cube"/>
                <MoveTo target_object="red cube" offset="-0.5;0.0" angle="0.0"/>
              </ReactiveFallback>
              <Place target_object="blue cube" relative_object="red cube" offset="0.0;0.0;0.06" angle="0.0"/>
            </ReactiveSequence>
          </ReactiveFallback>
        </ReactiveSequence>
        <AlwaysFailure/>
      </IfThenElse>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Condition ID="AtPos">
      <input_port name="target_object" type="std::string">the object acted on</input_port>
      <input_port name="relative_object" type="std::string">the object the pose is relative to</input_port>
      <input_port name="offset" type="std::string" default="0.0;0.0;0.0">offset from the relative object&apos;s centre, metres (x, y, z)</input_port>
      <input_port name="angle" type="double" default="0.0">yaw in the world frame, radians</input_port>
    </Condition>
    <Condition ID="Grasped">
      <input_port name="target_object" type="std::string">the object acted on</input_port>
    </Condition>
    <Condition ID="InContainer">
      <input_port name="target_object" type="std::string">the object acted on</input_port>
      <input_port name="relative_object" type="std::string">the container</input_port>
    </Condition>
    <Condition ID="RobotAt">
      <input_port name="target_object" type="std::string">the object the robot relates to</input_port>
      <input_port name="offset" type="std::string" default="0.0;0.0">base offset from the object&apos;s centre, metres (x, y)</input_port>
      <input_port name="angle" type="double" default="0.0">yaw in the world frame, radians</input_port>
    </Condition>
    <Condition ID="RobotNear">
      <input_port name="target_object" type="std::string">the object the robot relates to</input_port>
    </Condition>
    <Action ID="Grasp">
      <input_port name="target_object" type="std::string">the object acted on</input_port>
    </Action>
    <Action ID="Place">
      <input_port name="target_object" type="std::string">the object acted on</input_port>
      <input_port name="relative_object" type="std::string">the object the pose is relative to</input_port>
      <input_port name="offset" type="std::string" default="0.0;0.0;0.0">offset from the relative object&apos;s centre, metres (x, y, z)</input_port>
      <input_port name="angle" type="double" default="0.0">yaw in the world frame, radians</input_port>
    </Action>
    <Action ID="PlaceIn">
      <input_port name="target_object" type="std::string">the object acted on</input_port>
      <input_port name="relative_object" type="std::string">the container</input_port>
    </Action>
    <Action ID="MoveTo">
      <input_port name="target_object" type="std::string">the object the robot relates to</input_port>
      <input_port name="offset" type="std::string" default="0.0;0.0">base offset from the object&apos;s centre, metres (x, y)</input_port>
      <input_port name="angle" type="double" default="0.0">yaw in the world frame, radians</input_port>
    </Action>
    <Action ID="Idle"/>
  </TreeNodesModel>
</root>

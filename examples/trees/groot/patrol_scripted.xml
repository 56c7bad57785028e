<?xml version="1.0" encoding="UTF-8"?>
<!-- A patrol over three waypoints: LoopString pops one a tick into {waypoint}, which GoTo
     reads; a failed GoTo is retried up to three times. A ScriptCondition stands for GoTo (it
     fails once, at the kitchen), so BT.CPP runs the same tree without a robot. -->
<root BTCPP_format="4" main_tree_to_execute="Patrol">
  <BehaviorTree ID="Patrol">
    <Sequence>
      <Script code="tries := 0"/>
      <LoopString queue="dock;kitchen;door" value="{waypoint}">
        <RetryUntilSuccessful num_attempts="3">
          <ScriptCondition code="tries += 1; (waypoint == &apos;kitchen&apos; &amp;&amp; tries == 2) ? false : true"/>
        </RetryUntilSuccessful>
      </LoopString>
      <Script code="report := 'visited 3 waypoints in ' .. tries .. ' tries'"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
  </TreeNodesModel>
</root>

<!--
  This Behavior Tree undocks the robot, performs some token application, then returns to the dock.
  Shown below is an example of how you could use dock & undock actions in your application.
  
  Shown in the comment below is an example of how you could dock based on battery status as a possible common adaption:
  <ReactiveFallback name="DockIfBatteryLow">
    <inverter>
      <IsBatteryLow min_battery="0.2"/>
    </inverter>
    <DockRobot dock_id="{my_dock}">
  </ReactiveFallback>
-->

<root main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="ApplicationTaskWithDocking">
      <!-- Force application success so we always attempt docking -->
      <ForceSuccess>
        <Sequence>
          <!-- Undock the robot if currently on dock to start -->
          <ReactiveFallback name="UndockIfDocked">
            <inverter>
              <IsBatteryCharging/>
            </inverter>
            <UndockRobot dock_type="{dock_type}"/>
          </ReactiveFallback>
          <!-- Token Application -->
          <NavigateToPose goal="{picking_location}"/>
          <Wait wait_duration="5"/>
          <NavigateToPose goal="{placing_location}"/>
          <Wait wait_duration="5"/>
        </Sequence>
      </ForceSuccess>
      <!-- Always dock back at charger at end -->
      <DockRobot dock_id="{dock_id}"/>
    </Sequence>
  </BehaviorTree>
</root>

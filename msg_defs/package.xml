<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rocket_sim_msgs</name>
  <version>0.1.0</version>
  <description>Messages, services and actions of rocket_sim: wind profiles, flight events, landing statistics,
    sampled wind profiles and Monte Carlo batches.</description>
  <maintainer email="rocket-sim@example.org">rocket_sim developers</maintainer>
  <license>MIT</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>builtin_interfaces</depend>
  <!-- Required by rosidl for interface packages with actions (action_msgs) and services (service_msgs). -->
  <depend>action_msgs</depend>
  <depend>service_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>

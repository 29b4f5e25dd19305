<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rocket_sim</name>
  <version>0.1.0</version>
  <description>Stochastic six-degree-of-freedom flight simulator for passively controlled high-power rockets
    (Box, Bishop and Hunt), with Monte Carlo landing dispersion and ROS 2 nodes.</description>
  <maintainer email="rocket-sim@example.org">rocket_sim developers</maintainer>
  <license>MIT</license>

  <!-- Built before this package by colcon: the interfaces the nodes use. -->
  <depend>rocket_sim_msgs</depend>

  <!-- ROS packages the nodes import (tests/test_manifests.py checks this list against the imports). -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>action_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>

  <!-- Python libraries, by rosdep key. fluids has no rosdep key: `pip install fluids==1.3.1`
       (README, "On a ROS 2 Jazzy install"); nor has foxglove-sdk, which only the ground_station node
       needs (`pip install foxglove-sdk==0.30.3`, or foxglove_bridge instead of that node). -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pymap3d</exec_depend>
  <exec_depend>python3-h5py</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-mcap</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

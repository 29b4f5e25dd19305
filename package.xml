<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rocket_sim</name>
  <version>0.1.0</version>
  <description>Stochastic six-degree-of-freedom flight simulator for passively controlled high-power rockets
    (Box, Bishop and Hunt), with Monte Carlo landing dispersion and ROS 2 nodes.</description>
  <maintainer email="rocket-sim@example.org">rocket_sim developers</maintainer>
  <license>MIT</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

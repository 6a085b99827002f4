<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>propeller_sim</name>
  <version>0.1.0</version>
  <description>Simulator of the two-rotor wind-tunnel test stand: motor and propeller plant, speed loop, current sensor and encoder models, wind scenarios, and a node publishing motor state per rotor.</description>
  <maintainer email="windvec-maintainers@windvec.org">windvec maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>wind_msgs</exec_depend>
  <exec_depend>wind_vector_estimator</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

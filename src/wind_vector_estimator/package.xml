<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>wind_vector_estimator</name>
  <version>0.1.0</version>
  <description>Sensorless wind vector estimation from motor current and encoder speed: counter-torque observer, C_Q inversion and RLS fusion (pure core), ROS 2 nodes, entry script and offline replay.</description>
  <maintainer email="windvec-maintainers@windvec.org">windvec maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>wind_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- compiled kernels of the core (core/compiled: C_Q inversion, observer recursion) -->
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- CSV in/out of wind_replay and ROS 2 bags without rosbag2 (requirements-system.txt) -->
  <exec_depend>python3-pyarrow</exec_depend>
  <exec_depend>python3-rosbags</exec_depend>
  <!-- the node-graph test library (wind_vector_estimator.testing) ships with the package -->
  <exec_depend>python3-pytest</exec_depend>
  <exec_depend>domain_coordinator</exec_depend>

  <test_depend>python3-hypothesis</test_depend>
  <test_depend>std_msgs</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

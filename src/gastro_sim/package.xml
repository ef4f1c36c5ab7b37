<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>gastro_sim</name>
  <version>0.1.0</version>
  <description>Simulated rig: truth plant, pneumatics, sensor model, food content, lockstep sim time.</description>
  <maintainer email="gastro-dev@example.org">gastro developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>gastro_actuation</exec_depend>
  <exec_depend>gastro_bags</exec_depend>
  <exec_depend>gastro_control</exec_depend>
  <exec_depend>gastro_description</exec_depend>
  <exec_depend>gastro_ros</exec_depend>
  <exec_depend>gastro_sensors</exec_depend>
  <exec_depend>gastro_sequencer</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-distributed</exec_depend>

  <test_depend>gastro_testing</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <test_depend>std_msgs</test_depend>
  <test_depend>python3-rosbags</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

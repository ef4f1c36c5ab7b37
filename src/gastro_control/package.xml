<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>gastro_control</name>
  <version>0.1.0</version>
  <description>Controllers for the gastric simulator: FH-SDRE, feedback linearization + LQR, PD, open loop.</description>
  <maintainer email="gastro-dev@example.org">gastro developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>gastro_description</exec_depend>
  <exec_depend>gastro_ros</exec_depend>
  <exec_depend>gastro_sequencer</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rosbags</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>gastro_testing</test_depend>
  <test_depend>builtin_interfaces</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

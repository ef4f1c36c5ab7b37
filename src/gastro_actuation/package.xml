<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>gastro_actuation</name>
  <version>0.1.0</version>
  <description>Pressure/vacuum regulators and solenoids over I2C (PCA9685, MCP4728, MCP23017) with every safety rule.</description>
  <maintainer email="gastro-dev@example.org">gastro developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>gastro_description</exec_depend>
  <exec_depend>gastro_ros</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-smbus2</exec_depend>

  <test_depend>gastro_testing</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-scipy</test_depend>
  <test_depend>python3-yaml</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

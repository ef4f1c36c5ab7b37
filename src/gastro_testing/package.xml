<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>gastro_testing</name>
  <version>0.1.0</version>
  <description>Test-only support for gastro: register-level fakes of the rig, synthetic bags, node processes on an isolated DDS domain.</description>
  <maintainer email="gastro-dev@example.org">gastro developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>gastro_description</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-rosbags</exec_depend>

  <test_depend>python3-catkin-pkg</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

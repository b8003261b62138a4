<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>edt_controller_ros</name>
  <version>0.1.0</version>
  <description>Swappable current controllers for the EDT simulator: pure laws behind one shared ROS 2 node wrapper.</description>
  <maintainer email="edt-sim@users.noreply.github.com">EDT simulator team</maintainer>
  <license>Apache-2.0</license>

  <!-- What its modules import at run time (tests/test_package_deps.py checks it). -->
  <exec_depend>edt_msgs_py</exec_depend>
  <exec_depend>edt_validation</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>edt_sim_ros</name>
  <version>0.1.0</version>
  <description>Electrodynamic tether simulator: a ROS-free numerical core (ANCF tether, dumbbell, IGRF-13, OML) and the ROS 2 sim node.</description>
  <maintainer email="edt-sim@users.noreply.github.com">EDT simulator team</maintainer>
  <license>Apache-2.0</license>

  <!-- What its modules import at run time (tests/test_package_deps.py checks it). -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>edt_msgs_py</exec_depend>
  <exec_depend>edt_validation</exec_depend>
  <exec_depend>edt_controller_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosidl_runtime_py</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-zstandard</exec_depend>
  <!-- Not in rosdep when written (checked without network access, so to be confirmed):
       the conventional python3-<name>-pip keys (pip installs them; requirements.txt pins
       the versions). -->
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-backports-zstd-pip</exec_depend>
  <exec_depend>python3-distributed-pip</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>
  <exec_depend>python3-pyiri-pip</exec_depend>
  <exec_depend>python3-pymsis-pip</exec_depend>
  <exec_depend>python3-sgp4-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>edt_validation</name>
  <version>0.1.0</version>
  <description>Input validation of the EDT simulator, without ROS: named validators, one-line messages and the strict typing of YAML values (scenarios, law parameters, sweep files).</description>
  <maintainer email="edt-sim@users.noreply.github.com">EDT simulator team</maintainer>
  <license>Apache-2.0</license>

  <!-- What its modules import at run time (tests/test_package_deps.py checks it): the
       standard library only. -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

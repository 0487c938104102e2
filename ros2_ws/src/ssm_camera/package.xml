<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ssm_camera</name>
  <version>0.1.0</version>
  <description>Synthetic 1 kHz 128x128 mono8 camera on the sensor arm: pinhole model and renderer of the taped course.</description>
  <maintainer email="ssm-sim@example.org">ssm-sim developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ssm_common</exec_depend>
  <exec_depend>ssm_vehicle_sim</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

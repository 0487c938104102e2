<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ssm_bringup</name>
  <version>0.1.0</version>
  <description>Bring-up of ssm-sim: the node graph (config/graph.yaml), the scenarios, the launch file, the launcher of ./scripts/run with process supervision, the composed and headless runs, and the README table generator.</description>
  <maintainer email="ssm-sim@example.org">ssm-sim developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ssm_common</exec_depend>
  <exec_depend>ssm_bag</exec_depend>
  <exec_depend>ssm_vehicle_sim</exec_depend>
  <exec_depend>ssm_camera</exec_depend>
  <exec_depend>ssm_controller</exec_depend>
  <exec_depend>ssm_mocap</exec_depend>
  <exec_depend>ssm_recorder</exec_depend>
  <exec_depend>ssm_analysis</exec_depend>
  <exec_depend>ssm_view</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <!-- mcap and rosbags (PyPI, pinned in requirements.txt) have no rosdep keys -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ssm_bench</name>
  <version>0.1.0</version>
  <description>Benchmarks of ssm-sim (scripts/bench): the whole graph, its parts, the DDS floor, the renderer and the detector. Not a product package: nothing imports it.</description>
  <maintainer email="ssm-sim@example.org">ssm-sim developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ssm_common</exec_depend>
  <exec_depend>ssm_bag</exec_depend>
  <exec_depend>ssm_vehicle_sim</exec_depend>
  <exec_depend>ssm_camera</exec_depend>
  <exec_depend>ssm_controller</exec_depend>
  <exec_depend>ssm_recorder</exec_depend>
  <exec_depend>ssm_analysis</exec_depend>
  <exec_depend>ssm_bringup</exec_depend>
  <exec_depend>ssm_playback</exec_depend>
  <exec_depend>ssm_sweep</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <!-- mcap and rosbags (PyPI, pinned in requirements.txt) have no rosdep keys -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

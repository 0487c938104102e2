<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ssm_recorder</name>
  <version>0.1.0</version>
  <description>Recorder of ssm-sim: subscribes to the graph&apos;s topics and writes them, byte for byte, to an MCAP rosbag2 bag; reports its progress for lockstep back-pressure.</description>
  <maintainer email="ssm-sim@example.org">ssm-sim developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ssm_common</exec_depend>
  <exec_depend>ssm_bag</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <!-- mcap and rosbags (PyPI, pinned in requirements.txt) have no rosdep keys -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

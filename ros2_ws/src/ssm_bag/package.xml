<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ssm_bag</name>
  <version>0.1.0</version>
  <description>ROS-free rosbag2 MCAP library of ssm-sim: writer, reader, numpy arrays of the recorded topics, stamp-grid gap check, repair of damaged bags, and the scripts/bag command.</description>
  <maintainer email="ssm-sim@example.org">ssm-sim developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ssm_common</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- mcap, rosbags, zstandard, lz4 and zlib-ng come from PyPI, pinned in requirements.txt -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

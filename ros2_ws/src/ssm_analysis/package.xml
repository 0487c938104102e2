<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ssm_analysis</name>
  <version>0.1.0</version>
  <description>Analysis of ssm-sim bags: per-lap metrics, drift episodes, the paper&apos;s figures (Fig. 4, Figs. 8/9), comparison of runs; the scripts/analyze and scripts/compare commands.</description>
  <maintainer email="ssm-sim@example.org">ssm-sim developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ssm_common</exec_depend>
  <exec_depend>ssm_bag</exec_depend>
  <exec_depend>ssm_vehicle_sim</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <!-- matplotlib only for its DejaVu Sans font file (mpl-data), which the figures use -->
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- mcap and rosbags (PyPI, pinned in requirements.txt) have no rosdep keys -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

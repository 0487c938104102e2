<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ssm_sweep</name>
  <version>0.1.0</version>
  <description>Design-space sweeps of ssm-sim on Dask distributed: sweep specs, one point per headless run (or graph run), the stability criterion, results.csv and stability maps; the scripts/sweep command.</description>
  <maintainer email="ssm-sim@example.org">ssm-sim developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ssm_common</exec_depend>
  <exec_depend>ssm_vehicle_sim</exec_depend>
  <exec_depend>ssm_bag</exec_depend>
  <exec_depend>ssm_analysis</exec_depend>
  <exec_depend>ssm_bringup</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- dask and distributed (PyPI, pinned in requirements.txt) have no rosdep keys here -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

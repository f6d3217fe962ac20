<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rov_bringup</name>
  <version>0.1.0</version>
  <description>Bring-up of the node graph: its node table (rov_bringup.graph), process layouts, launch file graph.launch.py and run_graph with its MCAP recorder and report. The vehicle side is the simulator (rov_sim) or a driver (rov_driver); the evaluation is rov_eval.</description>
  <maintainer email="maintainers@rov-aftc.example">ROV AFTC maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ros_param_file</exec_depend>
  <exec_depend>rov_model</exec_depend>
  <exec_depend>rov_msgs_py</exec_depend>
  <exec_depend>rov_scenario</exec_depend>
  <exec_depend>rov_sim</exec_depend>
  <exec_depend>rov_driver</exec_depend>
  <exec_depend>rov_control</exec_depend>
  <exec_depend>rov_fdd</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>ros2bag</exec_depend>
  <exec_depend>rosbag2_storage_mcap</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- mcap (run_graph's recorder): pinned in requirements.txt, no rosdep key -->

  <test_depend>python3-pytest</test_depend>
  <!-- the linter pytest marker of the lint tests -->
  <test_depend>ament_lint</test_depend>
  <!-- test/test_flake8.py, test_pep257.py: ruff,
       pinned in the repository's requirements.txt (pip: scripts/setup.sh); ament_flake8's
       flake8 plugins and ament_pep257's pydocstyle are not in ROS 2 Jazzy's install -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

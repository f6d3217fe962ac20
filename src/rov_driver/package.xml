<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rov_driver</name>
  <version>0.1.0</version>
  <description>The vehicle side on a real vehicle, without the simulator: the vehicle driver node (navigation in, thruster forces out), the ArduSub driver node (MAVLink, also to ArduSub SITL) and the fault emulator node.</description>
  <maintainer email="maintainers@rov-aftc.example">ROV AFTC maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rov_msgs_py</exec_depend>
  <exec_depend>rov_model</exec_depend>
  <exec_depend>rov_scenario</exec_depend>
  <exec_depend>ros_param_file</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- the ArduSub driver (ardusub_driver_node); rosdep's key in rosdistro rosdep/python.yaml is
       the pip one (no distribution package): pymavlink, pinned 2.4.50 in requirements.txt -->
  <exec_depend>python3-pymavlink-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <!-- test/test_driver_algorithms.py (scipy.spatial.transform) -->
  <test_depend>python3-scipy</test_depend>
  <!-- the linter pytest marker of the lint tests -->
  <test_depend>ament_lint</test_depend>
  <!-- test/test_flake8.py, test_pep257.py: ruff,
       pinned in the repository's requirements.txt (pip: scripts/setup.sh); ament_flake8's
       flake8 plugins and ament_pep257's pydocstyle are not in ROS 2 Jazzy's install -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rclpy_cyclonedds</name>
  <version>0.1.0</version>
  <description>An rclpy-compatible runtime on Cyclone DDS: rclpy's API subset (nodes, topics, services, parameters, executors, clocks) on ROS 2's DDS mapping, with the Jazzy message definitions it knows and their REP 2011 type hashes, for machines without ROS 2.</description>
  <maintainer email="maintainers@rov-aftc.example">ROV AFTC maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ros_param_file</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- the Python binding of Cyclone DDS (PyPI cyclonedds, pinned in requirements.txt) has no rosdep key;
       it is imported only where the embedded backend is used (ROV_ROS_BACKEND=dds, or no rclpy) -->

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

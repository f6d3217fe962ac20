<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rov_eval</name>
  <version>0.1.0</version>
  <description>Evaluation without middleware: the pure-Python closed loop (plant + controller + FDD on the step objects the nodes hold), the Monte Carlo campaign that scores the diagnosis over randomized scenarios (locally or on a Dask cluster) with its report, and the FDD calibration.</description>
  <maintainer email="maintainers@rov-aftc.example">ROV AFTC maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ros_param_file</exec_depend>
  <exec_depend>rov_model</exec_depend>
  <exec_depend>rov_msgs_py</exec_depend>
  <exec_depend>rov_scenario</exec_depend>
  <exec_depend>rov_sim</exec_depend>
  <exec_depend>rov_control</exec_depend>
  <exec_depend>rov_fdd</exec_depend>
  <exec_depend>rov_bringup</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- dask / distributed (only for the campaign on a Dask cluster, option scheduler): pinned in requirements.txt, imported on demand -->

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

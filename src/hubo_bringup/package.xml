<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hubo_bringup</name>
  <version>0.1.0</version>
  <description>Starts and supervises the hubo_ws nodes, records bags with rosbags, plots what was recorded.</description>
  <maintainer email="maintainer@example.com">hubo_ws maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>hubo_description</exec_depend>
  <exec_depend>hubo_common</exec_depend>
  <exec_depend>hubo_interfaces</exec_depend>
  <exec_depend>hubo_kinematics</exec_depend>
  <exec_depend>hubo_trajectory</exec_depend>
  <exec_depend>hubo_dynamics</exec_depend>
  <exec_depend>hubo_vibration</exec_depend>
  <exec_depend>hubo_dashboard</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- PyPI: rosbags (bag writing/reading), matplotlib (report); in requirements.txt -->
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- the warm standby takes its node's command line as process title -->
  <exec_depend>python3-setproctitle</exec_depend>
  <exec_depend>ament_index_python</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-psutil</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

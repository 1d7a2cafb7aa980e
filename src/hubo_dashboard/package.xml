<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hubo_dashboard</name>
  <version>0.1.0</version>
  <description>The report's GUI as a live web page of the running suite: FK, IK, motions, live joint torques, the hip vibration loop and a 3D view of the legs.</description>
  <maintainer email="maintainer@example.com">hubo_ws maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>hubo_description</exec_depend>
  <exec_depend>hubo_common</exec_depend>
  <exec_depend>hubo_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <!-- PyPI: nicegui (the page: FastAPI, uvicorn, Vue/Quasar, ECharts, three.js); in
       requirements.txt -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-selenium</test_depend>
  <test_depend>hubo_kinematics</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

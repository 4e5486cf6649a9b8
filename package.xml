<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>compass_walker</name>
  <version>0.1.0</version>
  <description>
    Planar compass-gait biped walkers (flat, semicircular and virtual flat feet) with
    virtual passive dynamic walking controllers (CTR, UVPDW, virtual ankle torque):
    a ROS-free Python library and command-line runner, plus ROS 2 simulator,
    controller, analyzer and recorder nodes.
  </description>
  <maintainer email="compass-walker@example.org">compass_walker maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Run time: the nodes (rclpy, messages), the recorder (rosbags), the launch file and its
       rviz:=true (robot_state_publisher, rviz2), the CLI's plots and animations (matplotlib). -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>compass_walker_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz2</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- rosdistro rosdep/python.yaml key added by ros/rosdistro#37795 (pip package rosbags) -->
  <exec_depend>python3-rosbags-pip</exec_depend>

  <!-- Tests: the ament linters, pytest, sympy (test_models), catkin_pkg (package.xml checks),
       urdf_parser_py (the URDF test; ROS package urdfdom_py). -->
  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-sympy</test_depend>
  <test_depend>python3-catkin-pkg-modules</test_depend>
  <test_depend>urdfdom_py</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

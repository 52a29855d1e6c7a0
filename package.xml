<?xml version="1.0"?>
<!-- The ament manifest: `colcon build` (with colcon-ros-cargo) builds the cargo crate beside it
     and installs the binaries under lib/fluid_node/ and the files Cargo.toml lists in
     [package.metadata.ros] under share/fluid_node/. The node speaks DDS itself (ros2-client),
     so the message packages are run-time dependencies only: the interfaces it publishes,
     subscribes and serves, for the ROS tools that talk to it. -->
<package format="3">
  <name>fluid_node</name>
  <version>0.1.0</version>
  <description>A ROS 2 node that lets robots interact with water: PCISPH fluid, URDF bodies, solid-induced turbulence</description>
  <maintainer email="maintainers@fluid-node.example">fluid-node maintainers</maintainer>
  <license>MIT</license>
  <license>Apache-2.0</license>

  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <export>
    <build_type>ament_cargo</build_type>
  </export>
</package>

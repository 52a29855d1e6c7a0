<!-- ROS 2 XML launch file for fluid_node: `ros2 launch ./launch_scripts/fluid_node.launch.xml`.
     fluid_node is a cargo binary, not an ament package, so it runs as an <executable> with the
     ros-args a <node> would generate: a params file and remaps. -->
<launch>
  <arg name="root" default="$(dirname)/.."/>
  <arg name="binary" default="$(var root)/target/release/fluid_node"/>
  <arg name="params" default="$(var root)/launch_scripts/fluid_node_params.yaml"/>
  <executable cmd="$(var binary) --ros-args --params-file $(var params) -r /fluid_node/points:=/fluid/points -r /fluid_node/solid_points:=/fluid/solid_points" output="screen"/>
</launch>

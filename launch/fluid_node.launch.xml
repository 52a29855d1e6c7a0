<!-- ROS 2 XML launch file for fluid_node: `ros2 launch fluid_node fluid_node.launch.xml`.
     The same as fluid_node.launch.py: the installed node with a params file and no remaps;
     params:=<file> passes another params file, rviz:=true also starts rviz2 with the package's
     RViz config. -->
<launch>
  <arg name="params" default="$(find-pkg-share fluid_node)/launch/fluid_node_params.yaml" description="params file for fluid_node"/>
  <arg name="rviz" default="false" description="start rviz2 with the package's RViz config"/>
  <node pkg="fluid_node" exec="fluid_node" output="screen">
    <param from="$(var params)"/>
  </node>
  <node pkg="rviz2" exec="rviz2" args="-d $(find-pkg-share fluid_node)/rviz/fluid_node.rviz" output="screen" if="$(var rviz)"/>
</launch>

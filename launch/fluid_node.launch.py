"""ROS 2 launch file for fluid_node: `ros2 launch fluid_node fluid_node.launch.py`.

Starts the node installed by `colcon build` (lib/fluid_node/fluid_node) with a params file and no
remaps, so its topics are the documented ones (/fluid_node/points, /fluid_node/<link>/wrench, ...).
Arguments:
  params:=<file>  params file (default: share/fluid_node/launch/fluid_node_params.yaml)
  rviz:=true      also start rviz2 with share/fluid_node/rviz/fluid_node.rviz (default false)
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare


def generate_launch_description():
    share = FindPackageShare("fluid_node")
    return LaunchDescription([
        DeclareLaunchArgument(
            "params",
            default_value=PathJoinSubstitution([share, "launch", "fluid_node_params.yaml"]),
            description="params file for fluid_node",
        ),
        DeclareLaunchArgument(
            "rviz",
            default_value="false",
            description="start rviz2 with the package's RViz config",
        ),
        Node(
            package="fluid_node",
            executable="fluid_node",
            parameters=[LaunchConfiguration("params")],
            output="screen",
        ),
        Node(
            package="rviz2",
            executable="rviz2",
            arguments=["-d", PathJoinSubstitution([share, "rviz", "fluid_node.rviz"])],
            condition=IfCondition(LaunchConfiguration("rviz")),
            output="screen",
        ),
    ])

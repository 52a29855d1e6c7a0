"""ROS 2 launch file for fluid_node: `ros2 launch ./launch_scripts/fluid_node.launch.py`.

fluid_node is a cargo binary, not an ament package, so it runs as an ExecuteProcess with the
`--ros-args` that launch_ros's Node would generate: a params file and remaps. Arguments:
  binary:=<path>  (default: target/release/fluid_node next to this directory)
  params:=<file>  (default: launch_scripts/fluid_node_params.yaml)
Set the scene in the params file (`scene: path/to/scene.yaml`); without one the node runs its
embedded default scene.
"""
import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import LaunchConfiguration

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def generate_launch_description():
    binary = LaunchConfiguration("binary")
    params = LaunchConfiguration("params")
    return LaunchDescription([
        DeclareLaunchArgument("binary", default_value=os.path.join(ROOT, "target", "release", "fluid_node")),
        DeclareLaunchArgument("params", default_value=os.path.join(ROOT, "launch_scripts", "fluid_node_params.yaml")),
        ExecuteProcess(
            cmd=[
                binary, "--ros-args",
                "--params-file", params,
                "-r", "/fluid_node/points:=/fluid/points",
                "-r", "/fluid_node/solid_points:=/fluid/solid_points",
            ],
            output="screen",
        ),
    ])

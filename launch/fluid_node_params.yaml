# Node parameters for fluid_node (`fluid_node --help` lists them all, with types, defaults and
# units). The launch files in this directory and launch_scripts/run_fluid_node.sh pass this file
# with --params-file; `params:=<file>` passes another. Set `scene:` here to run another scene
# (the installed scenes are in share/fluid_node/config/); without one the node runs its embedded
# default scene.
/**:
  ros__parameters:
    world_frame: world
    real_time_factor: 1.0
    cloud_rate: 30.0
    tf_rate: 50.0
    cloud_decimation: 1
    pose_speed_limit: 2.0
    publish_tf: true
    qos_overrides./fluid_node/points.publisher.reliability: best_effort
    qos_overrides./fluid_node/points.publisher.depth: 5

# Parameters of the node under the interop test (tests/node_dds.rs): run until stopped, as fast as
# possible (the peer waits on /clock, in simulated time), gentle pose commands.
/**:
  ros__parameters:
    duration: 0.0
    real_time_factor: 0.0
    pose_speed_limit: 0.5
    cloud_rate: 10.0

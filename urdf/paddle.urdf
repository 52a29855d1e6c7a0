<?xml version="1.0"?>
<!-- A thin paddle, 0.01 (x) x 0.2 (y) x 0.15 (z) m, aluminium (2700 kg/m^3): a plate facing x,
     so it pushes water along x in 2D (the x-z plane) and 3D. Frame at its centre. -->
<robot name="paddle">
  <link name="paddle">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.81"/>
      <inertia ixx="0.00421875" ixy="0" ixz="0" iyy="0.0015255" iyz="0" izz="0.00270675"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.01 0.2 0.15"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.01 0.2 0.15"/>
      </geometry>
    </visual>
  </link>
</robot>

<?xml version="1.0"?>
<!-- An elastic bar, 0.2 (x) x 0.04 (y) x 0.02 (z) m, rubber-like (1100 kg/m^3); the scene makes it
     deformable. Frame at its centre. -->
<robot name="elastic_bar">
  <link name="bar">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.176"/>
      <inertia ixx="2.93333e-05" ixy="0" ixz="0" iyy="0.000592533" iyz="0" izz="0.000610133"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.2 0.04 0.02"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.2 0.04 0.02"/>
      </geometry>
    </visual>
  </link>
</robot>

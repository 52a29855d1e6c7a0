<?xml version="1.0"?>
<!-- A cylinder, radius 0.05 m, length 0.1 m, density 500 kg/m^3, its axis along y (URDF cylinders
     are along z; rpy rolls it) so the y = 0 section is a disc in 2D. Frame at its centre. -->
<robot name="cylinder">
  <link name="cylinder">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.392699"/>
      <inertia ixx="0.000572686" ixy="0" ixz="0" iyy="0.000490874" iyz="0" izz="0.000572686"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.1"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.1"/>
      </geometry>
    </visual>
  </link>
</robot>

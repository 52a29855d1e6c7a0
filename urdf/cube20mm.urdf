<?xml version="1.0"?>
<!-- A 20 mm cube, density 2120 kg/m^3 (sinks). Frame at its centre. -->
<robot name="cube20mm">
  <link name="box">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.016960"/>
      <inertia ixx="1.13067e-06" ixy="0" ixz="0" iyy="1.13067e-06" iyz="0" izz="1.13067e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.02"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.02"/>
      </geometry>
    </visual>
  </link>
</robot>

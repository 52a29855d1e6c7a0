<?xml version="1.0"?>
<!-- A sphere, radius 0.05 m, density 500 kg/m^3. Frame at its centre. -->
<robot name="sphere">
  <link name="sphere">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.261799"/>
      <inertia ixx="0.000261799" ixy="0" ixz="0" iyy="0.000261799" iyz="0" izz="0.000261799"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
    </visual>
  </link>
</robot>

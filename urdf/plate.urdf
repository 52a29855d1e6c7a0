<?xml version="1.0"?>
<!-- A plate 0.01 m thick (one particle spacing of the towed_body3d scene), 0.12 x 0.12 m, its normal
     along the link's x axis: the no-leak test tows it face-on. -->
<robot name="plate">
  <link name="plate">
    <inertial>
      <mass value="0.144"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.000346" ixy="0" ixz="0" iyy="0.000173" iyz="0" izz="0.000173"/>
    </inertial>
    <collision>
      <geometry><box size="0.01 0.12 0.12"/></geometry>
    </collision>
  </link>
</robot>

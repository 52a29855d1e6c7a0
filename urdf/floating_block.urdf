<?xml version="1.0"?>
<!-- The floating block of Qiu, Liu & Han 2017 (Sec. 3.3): 49 x 24 mm in the x-z plane, 0.1 m deep
     along y (2D scenes use its y = 0 cross-section), wood of 800.52 kg/m^3. -->
<robot name="floating_block">
  <link name="block">
    <inertial>
      <mass value="0.0941"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="8.29e-5" ixy="0" ixz="0" iyy="2.33e-5" iyz="0" izz="9.73e-5"/>
    </inertial>
    <collision>
      <geometry><box size="0.049 0.1 0.024"/></geometry>
    </collision>
  </link>
</robot>

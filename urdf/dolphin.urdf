<?xml version="1.0"?>
<!-- A dolphin-like swimmer for the paper's Fig. 7 (config/dolphin3d.yaml): the fish body of
     fish.urdf (meshes/fish.obj) scaled 4x, 1.2 m long along x (nose at +x = 0.6), 0.32 m tall,
     0.22 m wide, frame at the middle of its length, z up; and a horizontal fluke on a revolute
     joint `tail` about y at the peduncle (x = -0.52), so a joint oscillation beats the fluke up
     and down as a dolphin's. The fluke is a box 0.2 (x) x 0.36 (span, y) x 0.04 (z) m, two
     particle spacings thick at the paper's 3D r0 = 0.02 m (thinner parts are fragile).
     Mass properties: body at 1000 kg/m^3 (neutrally buoyant; fish.urdf's values times 4^3 and
     4^5), fluke 1000 kg/m^3. The scene drives both links kinematically. -->
<robot name="dolphin">
  <link name="body">
    <inertial>
      <origin xyz="0.139628 0 0" rpy="0 0 0"/>
      <mass value="36.5288"/>
      <inertia ixx="0.262807" ixy="0" ixz="0" iyy="2.255655" iyz="0" izz="2.165701"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://fluid_node/meshes/fish.obj" scale="4 4 4"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://fluid_node/meshes/fish.obj" scale="4 4 4"/>
      </geometry>
    </visual>
  </link>

  <joint name="tail" type="revolute">
    <parent link="body"/>
    <child link="fluke"/>
    <origin xyz="-0.52 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="100" velocity="10"/>
  </joint>

  <link name="fluke">
    <inertial>
      <origin xyz="-0.1 0 0" rpy="0 0 0"/>
      <mass value="2.88"/>
      <inertia ixx="0.0314880" ixy="0" ixz="0" iyy="0.0099840" iyz="0" izz="0.0407040"/>
    </inertial>
    <collision>
      <origin xyz="-0.1 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.2 0.36 0.04"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.1 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.2 0.36 0.04"/>
      </geometry>
    </visual>
  </link>
</robot>

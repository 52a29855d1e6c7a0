<?xml version="1.0"?>
<!-- A streamlined fish/dolphin-like body, 0.3 m long along x (nose at +x), z up, frame at the
     middle of its length. Mesh: meshes/fish.obj, written by meshes/generate_fish.py, which also
     prints the mass properties used here: the solid at 1000 kg/m^3 (neutrally buoyant). -->
<robot name="fish">
  <link name="body">
    <inertial>
      <origin xyz="0.034907 0 0" rpy="0 0 0"/>
      <mass value="0.570762"/>
      <inertia ixx="2.566475e-04" ixy="0" ixz="0" iyy="2.202788e-03" iyz="0" izz="2.114942e-03"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://fluid_node/meshes/fish.obj"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://fluid_node/meshes/fish.obj"/>
      </geometry>
    </visual>
  </link>
</robot>

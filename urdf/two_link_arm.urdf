<?xml version="1.0"?>
<!-- A planar two-link arm with a paddle blade at its end, moving in the x-z plane.

     base (root, fixed where the scene puts it): a 0.08 x 0.08 x 0.1 m pedestal, frame at its
     bottom centre.
     shoulder: revolute about y, 0.1 m above the base frame.
     upper_arm: 0.2 m along its +x (meshes/arm_link.stl).
     elbow: revolute about y, at x = 0.2 m of upper_arm.
     forearm: 0.15 m along its +x (arm_link.stl scaled 0.75 along x).
     blade_mount: fixed, at x = 0.15 m of forearm.
     blade: a 0.08 x 0.08 x 0.01 m plate along its +x (meshes/paddle_blade.stl), faces along z.

     At q = 0 the arm points along +x. A positive angle about +y turns +x towards -z, so with
     q = (q1, q2): elbow = (0.2 cos q1, 0, 0.1 - 0.2 sin q1),
     blade = elbow + 0.15 (cos(q1 + q2), 0, -sin(q1 + q2)).
     Links are aluminium (2700 kg/m^3). -->
<robot name="two_link_arm">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00273333" ixy="0" ixz="0" iyy="0.00273333" iyz="0" izz="0.00213333"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry>
        <box size="0.08 0.08 0.1"/>
      </geometry>
    </collision>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="50" velocity="6"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.486"/>
      <inertia ixx="7.29e-05" ixy="0" ixz="0" iyy="0.00165645" iyz="0" izz="0.00165645"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://fluid_node/meshes/arm_link.stl"/>
      </geometry>
    </collision>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="30" velocity="6"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0.075 0 0" rpy="0 0 0"/>
      <mass value="0.3645"/>
      <inertia ixx="5.4675e-05" ixy="0" ixz="0" iyy="0.000710775" iyz="0" izz="0.000710775"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://fluid_node/meshes/arm_link.stl" scale="0.75 1 1"/>
      </geometry>
    </collision>
  </link>

  <joint name="blade_mount" type="fixed">
    <parent link="forearm"/>
    <child link="blade"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
  </joint>

  <link name="blade">
    <inertial>
      <origin xyz="0.04 0 0" rpy="0 0 0"/>
      <mass value="0.1728"/>
      <inertia ixx="9.36e-05" ixy="0" ixz="0" iyy="9.36e-05" iyz="0" izz="0.00018432"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://fluid_node/meshes/paddle_blade.stl"/>
      </geometry>
    </collision>
  </link>
</robot>

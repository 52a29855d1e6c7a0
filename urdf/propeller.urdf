<?xml version="1.0"?>
<!-- A propeller spinning about y: an aluminium hub (cylinder r 0.02, length 0.04 m along y) and 3 box
     blades in the x-z plane, so its y = 0 section (2D) is a disc with 3 spokes. Frame at the hub centre. -->
<robot name="propeller">
  <link name="propeller">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.237777"/>
      <inertia ixx="0.000203226" ixy="0" ixz="0" iyy="0.00035667" iyz="0" izz="0.000203226"/>
    </inertial>
    <!-- hub: cylinder rolled so its axis is y -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.04"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.04"/>
      </geometry>
    </visual>
    <!-- 3 blades, 0.07 m long (radial), 0.03 m chord, 0.006 m thick, at 120 degree steps about y, pitched 20 degrees
         about their radial axis: rpy = (pitch, phi, 0) is R = Ry(phi) Rx(pitch) -->
    <collision>
      <origin xyz="0.053 0 0" rpy="0.3490658503988659 0 0"/>
      <geometry>
        <box size="0.07 0.03 0.006"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0.053 0 0" rpy="0.3490658503988659 0 0"/>
      <geometry>
        <box size="0.07 0.03 0.006"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.0265 0 -0.045899346400575516" rpy="0.3490658503988659 2.0943951023931953 0"/>
      <geometry>
        <box size="0.07 0.03 0.006"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.0265 0 -0.045899346400575516" rpy="0.3490658503988659 2.0943951023931953 0"/>
      <geometry>
        <box size="0.07 0.03 0.006"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.0265 0 0.045899346400575516" rpy="0.3490658503988659 4.1887902047863905 0"/>
      <geometry>
        <box size="0.07 0.03 0.006"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.0265 0 0.045899346400575516" rpy="0.3490658503988659 4.1887902047863905 0"/>
      <geometry>
        <box size="0.07 0.03 0.006"/>
      </geometry>
    </visual>
  </link>
</robot>

<?xml version="1.0"?>
<!--
  TurtleBot3 Waffle Pi, simplified for pybullet.
  Dimensions follow ROBOTIS' turtlebot3_waffle_pi.urdf.xacro: base collision box 0.266 x 0.266 x 0.094 m
  centred 0.064 m behind the wheel axle, wheel radius 0.033 m, wheel separation 0.287 m, two rear
  casters, LDS-01 lidar joint at (-0.064, 0, 0.122) and Raspberry Pi camera joint at (0.073, -0.011, 0.084)
  relative to base_link. ROBOTIS places base_link 0.010 m above base_footprint; here the root link is the
  footprint itself (the point midway between the wheels, on the ground), so every joint below carries that
  0.010 m. The robot's pose (x, y, theta) is the pose of this root link.
-->
<robot name="turtlebot3_waffle_pi">
  <material name="dark"><color rgba="0.2 0.2 0.2 1.0"/></material>
  <material name="light"><color rgba="0.6 0.6 0.6 1.0"/></material>

  <link name="base_footprint">
    <inertial>
      <origin xyz="-0.064 0 0.057"/>
      <mass value="1.37"/>
      <inertia ixx="0.0089" ixy="0" ixz="0" iyy="0.0089" iyz="0" izz="0.0161"/>
    </inertial>
    <visual>
      <origin xyz="-0.064 0 0.057"/>
      <geometry><box size="0.266 0.266 0.094"/></geometry>
      <material name="light"/>
    </visual>
    <collision>
      <origin xyz="-0.064 0 0.057"/>
      <geometry><box size="0.266 0.266 0.094"/></geometry>
    </collision>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_footprint"/>
    <child link="wheel_left_link"/>
    <origin xyz="0 0.1435 0.033" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_left_link">
    <inertial>
      <mass value="0.0285"/>
      <inertia ixx="1.1e-05" ixy="0" ixz="0" iyy="1.1e-05" iyz="0" izz="2.0e-05"/>
    </inertial>
    <visual><geometry><cylinder length="0.018" radius="0.033"/></geometry><material name="dark"/></visual>
    <collision><geometry><cylinder length="0.018" radius="0.033"/></geometry></collision>
  </link>

  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_footprint"/>
    <child link="wheel_right_link"/>
    <origin xyz="0 -0.1435 0.033" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_right_link">
    <inertial>
      <mass value="0.0285"/>
      <inertia ixx="1.1e-05" ixy="0" ixz="0" iyy="1.1e-05" iyz="0" izz="2.0e-05"/>
    </inertial>
    <visual><geometry><cylinder length="0.018" radius="0.033"/></geometry><material name="dark"/></visual>
    <collision><geometry><cylinder length="0.018" radius="0.033"/></geometry></collision>
  </link>

  <!-- Rear casters as frictionless spheres touching the ground (friction is removed in code). -->
  <joint name="caster_back_left_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="caster_back_left_link"/>
    <origin xyz="-0.177 0.064 0.005"/>
  </joint>
  <link name="caster_back_left_link">
    <inertial><mass value="0.005"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
    <collision><geometry><sphere radius="0.005"/></geometry></collision>
  </link>
  <joint name="caster_back_right_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="caster_back_right_link"/>
    <origin xyz="-0.177 -0.064 0.005"/>
  </joint>
  <link name="caster_back_right_link">
    <inertial><mass value="0.005"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
    <collision><geometry><sphere radius="0.005"/></geometry></collision>
  </link>

  <joint name="scan_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_scan"/>
    <origin xyz="-0.064 0 0.132"/>
  </joint>
  <link name="base_scan">
    <inertial><mass value="0.114"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 -0.0115"/><geometry><cylinder length="0.0315" radius="0.055"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0 0 -0.0115"/><geometry><cylinder length="0.0315" radius="0.055"/></geometry></collision>
  </link>

  <joint name="camera_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="camera_link"/>
    <origin xyz="0.073 -0.011 0.094"/>
  </joint>
  <link name="camera_link">
    <inertial><mass value="0.003"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
</robot>

<?xml version="1.0"?>
<robot name="test-arm">
  <link name="base"/>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0.2 -0.1 0.3"/>
      <mass value="20"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <link name="lift">
    <inertial>
      <origin xyz="0.01 0 0.05" rpy="0.2 -0.1 0.3"/>
      <mass value="8"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <link name="l1">
    <inertial>
      <origin xyz="0 0.02 0.07" rpy="0.2 -0.1 0.3"/>
      <mass value="3"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <link name="l2">
    <inertial>
      <origin xyz="0.15 0 0.01" rpy="0.2 -0.1 0.3"/>
      <mass value="2.5"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <link name="l3">
    <inertial>
      <origin xyz="0.05 0.01 0" rpy="0.2 -0.1 0.3"/>
      <mass value="1.5"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <link name="tcp"/>
  <link name="finger_l">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0.2 -0.1 0.3"/>
      <mass value="0.1"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <link name="finger_r">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0.2 -0.1 0.3"/>
      <mass value="0.1"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <link name="r1">
    <inertial>
      <origin xyz="0 -0.02 0.07" rpy="0.2 -0.1 0.3"/>
      <mass value="3"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <link name="r2">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0.2 -0.1 0.3"/>
      <mass value="2.5"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <joint name="torso_fixed" type="fixed">
    <parent link="base"/>
    <child link="torso"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="torso_lift" type="prismatic">
    <parent link="torso"/>
    <child link="lift"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.3" upper="0.4" velocity="0.5" effort="10"/>
  </joint>
  <joint name="l1" type="revolute">
    <parent link="lift"/>
    <child link="l1"/>
    <origin xyz="0 0.2 0.1" rpy="0.3 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2.5" velocity="3" effort="10"/>
  </joint>
  <joint name="l2" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2.5" velocity="3" effort="10"/>
  </joint>
  <joint name="l3" type="revolute">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0.3 0 0" rpy="0 0 0.4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2.5" velocity="3" effort="10"/>
  </joint>
  <joint name="tcp_joint" type="fixed">
    <parent link="l3"/>
    <child link="tcp"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="finger_l" type="prismatic">
    <parent link="l3"/>
    <child link="finger_l"/>
    <origin xyz="0.12 0.01 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="0.4" velocity="0.5" effort="10"/>
  </joint>
  <joint name="finger_r" type="prismatic">
    <parent link="l3"/>
    <child link="finger_r"/>
    <mimic joint="finger_l" multiplier="-1" offset="0.01"/>
    <origin xyz="0.12 -0.01 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3" upper="0.4" velocity="0.5" effort="10"/>
  </joint>
  <joint name="r1" type="revolute">
    <parent link="lift"/>
    <child link="r1"/>
    <origin xyz="0 -0.2 0.1" rpy="-0.3 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2.5" velocity="3" effort="10"/>
  </joint>
  <joint name="r2" type="revolute">
    <parent link="r1"/>
    <child link="r2"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2" upper="2.5" velocity="3" effort="10"/>
  </joint>
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
</robot>

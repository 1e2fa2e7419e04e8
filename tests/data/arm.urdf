<?xml version="1.0"?>
<!-- A five-joint arm written for symdyn's tests: revolute joints about unaligned axes, origins with
     roll-pitch-yaw, inertials with rotated frames and products of inertia, a prismatic joint, a
     continuous wrist, a fixed tool with its own mass (merged into the wrist), and damping. -->
<robot name="test_arm">
  <material name="steel"><color rgba="0.6 0.6 0.65 1"/></material>
  <link name="base_link">
    <inertial><mass value="4.0"/><inertia ixx="0.02" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.08" length="0.1"/></geometry><material name="steel"/></visual>
  </link>
  <link name="shoulder">
    <inertial>
      <origin xyz="0.01 -0.02 0.07" rpy="0.1 -0.2 0.3"/>
      <mass value="2.5"/>
      <inertia ixx="0.011" iyy="0.013" izz="0.007" ixy="0.0004" ixz="-0.0003" iyz="0.0002"/>
    </inertial>
    <visual><origin xyz="0 0 0.07"/><geometry><box size="0.1 0.1 0.14"/></geometry></visual>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.15 0.01 0.0" rpy="0 1.5707963267948966 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.021" iyy="0.0205" izz="0.002" ixy="0.0001" ixz="0" iyz="-0.0002"/>
    </inertial>
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/><geometry><capsule radius="0.04" length="0.3"/></geometry></collision>
  </link>
  <link name="slider">
    <inertial>
      <origin xyz="0.05 0 0.01"/>
      <mass value="0.9"/>
      <inertia ixx="0.0012" iyy="0.003" izz="0.0031" ixy="0" ixz="0.0001" iyz="0"/>
    </inertial>
  </link>
  <link name="wrist">
    <inertial>
      <origin xyz="0 0.02 0.03" rpy="0.3 0.2 0.1"/>
      <mass value="0.6"/>
      <inertia ixx="0.0009" iyy="0.0008" izz="0.0005" ixy="0.00002" ixz="0.00001" iyz="-0.00003"/>
    </inertial>
    <visual><geometry><sphere radius="0.04"/></geometry></visual>
  </link>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" iyy="0.0004" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><geometry><mesh filename="package://test_arm/meshes/tool.stl" scale="0.001 0.001 0.001"/></geometry></visual>
  </link>
  <link name="tool_tip"/>
  <joint name="base_yaw" type="revolute">
    <parent link="base_link"/><child link="shoulder"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="150" velocity="3.1"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder"/><child link="upper_arm"/>
    <origin xyz="0.02 0.0 0.14" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2.0" upper="2.0" effort="150" velocity="3.1"/>
  </joint>
  <joint name="extend" type="prismatic">
    <parent link="upper_arm"/><child link="slider"/>
    <origin xyz="0.3 0 0" rpy="-0.3 0.25 0.1"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="300" velocity="0.5"/>
  </joint>
  <joint name="wrist_roll" type="continuous">
    <parent link="slider"/><child link="wrist"/>
    <origin xyz="0.1 0.0 0.02" rpy="0 -0.5 0"/>
    <axis xyz="0.2 -0.4 0.8944271909999159"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="wrist"/><child link="tool"/>
    <origin xyz="0 0 0.06" rpy="0.2 0 -0.7"/>
  </joint>
  <joint name="tip" type="fixed">
    <parent link="tool"/><child link="tool_tip"/>
    <origin xyz="0 0 0.1"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- A small four-legged tree written for symdyn's tests: a trunk with four three-joint legs (hip
     abduction, hip and knee flexion), each on its own branch; feet as fixed, massive links. -->
<robot name="test_quadruped">
  <link name="trunk">
    <inertial><origin xyz="0.01 0 0.02"/><mass value="12.0"/>
      <inertia ixx="0.15" iyy="0.35" izz="0.4" ixy="0.002" ixz="-0.01" iyz="0.001"/></inertial>
    <visual><geometry><box size="0.6 0.3 0.15"/></geometry></visual>
  </link>
  <link name="lf_hip"><inertial><origin xyz="0 0.03 0"/><mass value="1.1"/>
    <inertia ixx="0.0012" iyy="0.001" izz="0.0011" ixy="0.0001" ixz="0" iyz="0"/></inertial></link>
  <link name="lf_thigh"><inertial><origin xyz="0 0 -0.1" rpy="0.05 0 0"/><mass value="1.4"/>
    <inertia ixx="0.006" iyy="0.006" izz="0.0008" ixy="0" ixz="0.0002" iyz="0"/></inertial></link>
  <link name="lf_shank"><inertial><origin xyz="0 0 -0.11"/><mass value="0.3"/>
    <inertia ixx="0.0015" iyy="0.0015" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="lf_foot"><inertial><mass value="0.05"/>
    <inertia ixx="0.00001" iyy="0.00001" izz="0.00001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <joint name="lf_haa" type="revolute"><parent link="trunk"/><child link="lf_hip"/>
    <origin xyz="0.25 0.12 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="40" velocity="10"/></joint>
  <joint name="lf_hfe" type="revolute"><parent link="lf_hip"/><child link="lf_thigh"/>
    <origin xyz="0 0.08 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="40" velocity="10"/></joint>
  <joint name="lf_kfe" type="revolute"><parent link="lf_thigh"/><child link="lf_shank"/>
    <origin xyz="0 0 -0.22" rpy="0 0.1 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="0" effort="40" velocity="10"/></joint>
  <joint name="lf_foot_fixed" type="fixed"><parent link="lf_shank"/><child link="lf_foot"/>
    <origin xyz="0 0 -0.23"/></joint>
  <link name="rf_hip"><inertial><origin xyz="0 -0.03 0"/><mass value="1.1"/>
    <inertia ixx="0.0012" iyy="0.001" izz="0.0011" ixy="0.0001" ixz="0" iyz="0"/></inertial></link>
  <link name="rf_thigh"><inertial><origin xyz="0 0 -0.1" rpy="0.05 0 0"/><mass value="1.4"/>
    <inertia ixx="0.006" iyy="0.006" izz="0.0008" ixy="0" ixz="0.0002" iyz="0"/></inertial></link>
  <link name="rf_shank"><inertial><origin xyz="0 0 -0.11"/><mass value="0.3"/>
    <inertia ixx="0.0015" iyy="0.0015" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="rf_foot"><inertial><mass value="0.05"/>
    <inertia ixx="0.00001" iyy="0.00001" izz="0.00001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <joint name="rf_haa" type="revolute"><parent link="trunk"/><child link="rf_hip"/>
    <origin xyz="0.25 -0.12 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="40" velocity="10"/></joint>
  <joint name="rf_hfe" type="revolute"><parent link="rf_hip"/><child link="rf_thigh"/>
    <origin xyz="0 -0.08 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="40" velocity="10"/></joint>
  <joint name="rf_kfe" type="revolute"><parent link="rf_thigh"/><child link="rf_shank"/>
    <origin xyz="0 0 -0.22" rpy="0 0.1 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="0" effort="40" velocity="10"/></joint>
  <joint name="rf_foot_fixed" type="fixed"><parent link="rf_shank"/><child link="rf_foot"/>
    <origin xyz="0 0 -0.23"/></joint>
  <link name="lh_hip"><inertial><origin xyz="0 0.03 0"/><mass value="1.1"/>
    <inertia ixx="0.0012" iyy="0.001" izz="0.0011" ixy="0.0001" ixz="0" iyz="0"/></inertial></link>
  <link name="lh_thigh"><inertial><origin xyz="0 0 -0.1" rpy="0.05 0 0"/><mass value="1.4"/>
    <inertia ixx="0.006" iyy="0.006" izz="0.0008" ixy="0" ixz="0.0002" iyz="0"/></inertial></link>
  <link name="lh_shank"><inertial><origin xyz="0 0 -0.11"/><mass value="0.3"/>
    <inertia ixx="0.0015" iyy="0.0015" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="lh_foot"><inertial><mass value="0.05"/>
    <inertia ixx="0.00001" iyy="0.00001" izz="0.00001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <joint name="lh_haa" type="revolute"><parent link="trunk"/><child link="lh_hip"/>
    <origin xyz="-0.25 0.12 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="40" velocity="10"/></joint>
  <joint name="lh_hfe" type="revolute"><parent link="lh_hip"/><child link="lh_thigh"/>
    <origin xyz="0 0.08 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="40" velocity="10"/></joint>
  <joint name="lh_kfe" type="revolute"><parent link="lh_thigh"/><child link="lh_shank"/>
    <origin xyz="0 0 -0.22" rpy="0 0.1 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="0" effort="40" velocity="10"/></joint>
  <joint name="lh_foot_fixed" type="fixed"><parent link="lh_shank"/><child link="lh_foot"/>
    <origin xyz="0 0 -0.23"/></joint>
  <link name="rh_hip"><inertial><origin xyz="0 -0.03 0"/><mass value="1.1"/>
    <inertia ixx="0.0012" iyy="0.001" izz="0.0011" ixy="0.0001" ixz="0" iyz="0"/></inertial></link>
  <link name="rh_thigh"><inertial><origin xyz="0 0 -0.1" rpy="0.05 0 0"/><mass value="1.4"/>
    <inertia ixx="0.006" iyy="0.006" izz="0.0008" ixy="0" ixz="0.0002" iyz="0"/></inertial></link>
  <link name="rh_shank"><inertial><origin xyz="0 0 -0.11"/><mass value="0.3"/>
    <inertia ixx="0.0015" iyy="0.0015" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="rh_foot"><inertial><mass value="0.05"/>
    <inertia ixx="0.00001" iyy="0.00001" izz="0.00001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <joint name="rh_haa" type="revolute"><parent link="trunk"/><child link="rh_hip"/>
    <origin xyz="-0.25 -0.12 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="40" velocity="10"/></joint>
  <joint name="rh_hfe" type="revolute"><parent link="rh_hip"/><child link="rh_thigh"/>
    <origin xyz="0 -0.08 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="40" velocity="10"/></joint>
  <joint name="rh_kfe" type="revolute"><parent link="rh_thigh"/><child link="rh_shank"/>
    <origin xyz="0 0 -0.22" rpy="0 0.1 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="0" effort="40" velocity="10"/></joint>
  <joint name="rh_foot_fixed" type="fixed"><parent link="rh_shank"/><child link="rh_foot"/>
    <origin xyz="0 0 -0.23"/></joint>
</robot>

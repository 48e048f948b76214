<?xml version="1.0"?>
<!-- KUKA LWR IV, authored for otg-servo from the numbers in docs/FACTS.md section 4.
     Provenance and uncertainty of every number: README.md beside this file.
     Frames: every link frame sits on its joint axis; at q = 0 all frames are parallel to the base
     frame (lwr_link_0, z up). Joint i moves lwr_link_i. The flange frame lwr_flange is the last link. -->
<!-- Collision model: per moving link a cylinder of radius 0.07 m from its joint to the next joint
     and a sphere of the same radius on the next joint (together they cover a capsule); the wrist
     (A5 to A6) is one sphere; the base a cylinder; the flange a small disc. Visuals repeat them. -->
<robot name="kuka_lwr4">
  <link name="lwr_link_0">
    <inertial>
      <origin xyz="-0.0006 0 0.0482" rpy="0 0 0"/>
      <mass value="1.2103"/>
      <inertia ixx="0.02626" ixy="0" ixz="0" iyy="0.02807" iyz="0" izz="0.0307"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.051" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.102"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.051" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.102"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_1">
    <inertial>
      <origin xyz="0 0.0233 0.1181" rpy="0 0 0"/>
      <mass value="2.3034"/>
      <inertia ixx="0.01561" ixy="0" ixz="0" iyy="0.01535" iyz="0.00319" izz="0.00441"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10425" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.2085"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0.2085" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.10425" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.2085"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.2085" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_2">
    <inertial>
      <origin xyz="0 -0.0327 0.0737" rpy="0 0 0"/>
      <mass value="2.3034"/>
      <inertia ixx="0.01423" ixy="0" ixz="0" iyy="0.01413" iyz="0.00228" izz="0.00425"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.09575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1915"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0.1915" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.09575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1915"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.1915" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_3">
    <inertial>
      <origin xyz="0 -0.0233 0.1182" rpy="0 0 0"/>
      <mass value="2.3034"/>
      <inertia ixx="0.01561" ixy="0" ixz="0" iyy="0.01535" iyz="-0.00319" izz="0.00441"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10425" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.2085"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0.2085" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.10425" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.2085"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.2085" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_4">
    <inertial>
      <origin xyz="0 0.0327 0.0737" rpy="0 0 0"/>
      <mass value="2.3034"/>
      <inertia ixx="0.01423" ixy="0" ixz="0" iyy="0.01413" iyz="-0.00228" izz="0.00425"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.09575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1915"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0.1915" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.09575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1915"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.1915" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_5">
    <inertial>
      <origin xyz="0 0.0208 0.0862" rpy="0 0 0"/>
      <mass value="1.6006"/>
      <inertia ixx="0.00881" ixy="0" ixz="0" iyy="0.00814" iyz="0.00261" izz="0.0036"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.09925" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1985"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0.1985" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.09925" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1985"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.1985" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_6">
    <inertial>
      <origin xyz="0 -0.0045 -0.003" rpy="0 0 0"/>
      <mass value="1.493"/>
      <inertia ixx="0.02985" ixy="0" ixz="0" iyy="0.02998" iyz="0" izz="0.03236"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.039" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.039" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_7">
    <inertial>
      <origin xyz="0 0 -0.0158" rpy="0 0 0"/>
      <mass value="0.1087"/>
      <inertia ixx="5.2e-05" ixy="0" ixz="0" iyy="5.2e-05" iyz="0" izz="8.7e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.03"/></geometry>
    </collision>
  </link>
  <!-- Flange (tool mounting plate) frame: massless, at the A6 axis, 1.1785 m above the base at q = 0. -->
  <link name="lwr_flange"/>
  <!-- A1: axis 0 0 1, 0.102 m above the previous joint frame -->
  <joint name="lwr_a1" type="revolute">
    <parent link="lwr_link_0"/>
    <child link="lwr_link_1"/>
    <origin xyz="0 0 0.102" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="176" velocity="1.919862177"/>
  </joint>
  <!-- A2: axis 0 -1 0, 0.2085 m above the previous joint frame -->
  <joint name="lwr_a2" type="revolute">
    <parent link="lwr_link_1"/>
    <child link="lwr_link_2"/>
    <origin xyz="0 0 0.2085" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="176" velocity="1.919862177"/>
  </joint>
  <!-- E1: axis 0 0 1, 0.1915 m above the previous joint frame -->
  <joint name="lwr_e1" type="revolute">
    <parent link="lwr_link_2"/>
    <child link="lwr_link_3"/>
    <origin xyz="0 0 0.1915" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="100" velocity="2.234021443"/>
  </joint>
  <!-- A3: axis 0 1 0, 0.2085 m above the previous joint frame -->
  <joint name="lwr_a3" type="revolute">
    <parent link="lwr_link_3"/>
    <child link="lwr_link_4"/>
    <origin xyz="0 0 0.2085" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="100" velocity="2.234021443"/>
  </joint>
  <!-- A4: axis 0 0 1, 0.1915 m above the previous joint frame -->
  <joint name="lwr_a4" type="revolute">
    <parent link="lwr_link_4"/>
    <child link="lwr_link_5"/>
    <origin xyz="0 0 0.1915" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="100" velocity="3.560471674"/>
  </joint>
  <!-- A5: axis 0 -1 0, 0.1985 m above the previous joint frame -->
  <joint name="lwr_a5" type="revolute">
    <parent link="lwr_link_5"/>
    <child link="lwr_link_6"/>
    <origin xyz="0 0 0.1985" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="38" velocity="3.211405824"/>
  </joint>
  <!-- A6: axis 0 0 1, 0.078 m above the previous joint frame -->
  <joint name="lwr_a6" type="revolute">
    <parent link="lwr_link_6"/>
    <child link="lwr_link_7"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="38" velocity="3.211405824"/>
  </joint>
  <joint name="lwr_flange_joint" type="fixed">
    <parent link="lwr_link_7"/>
    <child link="lwr_flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>

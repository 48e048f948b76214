<?xml version="1.0"?>
<!-- Branched test robot for otg-servo's model tests: a prismatic lift, a torso with a chest merged
     through a fixed joint, and two 2-joint arms (one with an unaligned axis and rotated origins),
     plus a prismatic slide at the right hand. Made-up numbers; not a real robot.
     Joint names sort alphabetically in depth-first order, so Pinocchio (which orders children by
     joint name) and otg-servo (file order) number the coordinates the same way. -->
<robot name="two_arm_torso">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="10"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>
    </inertial>
  </link>
  <link name="torso">
    <inertial>
      <origin xyz="0.01 -0.02 0.15" rpy="0.1 0.2 -0.3"/>
      <mass value="5"/>
      <inertia ixx="0.08" ixy="0.002" ixz="-0.001" iyy="0.07" iyz="0.003" izz="0.04"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.15"/>
      <geometry><box size="0.3 0.2 0.3"/></geometry>
    </collision>
  </link>
  <link name="chest">
    <inertial>
      <origin xyz="0 0.01 0.05"/>
      <mass value="2"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.025"/>
    </inertial>
  </link>
  <link name="left_upper">
    <inertial>
      <origin xyz="0.02 0 0.12"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0.0005" ixz="0" iyy="0.012" iyz="-0.0004" izz="0.003"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.125"/>
      <geometry><cylinder radius="0.05" length="0.15"/></geometry>
    </collision>
  </link>
  <link name="left_lower">
    <inertial>
      <origin xyz="0 0.01 0.1" rpy="0.4 0 0.2"/>
      <mass value="1"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.007" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="left_tool"/>
  <link name="right_upper">
    <inertial>
      <origin xyz="-0.01 0.02 0.11"/>
      <mass value="1.5"/>
      <inertia ixx="0.011" ixy="0" ixz="0.0003" iyy="0.010" iyz="0" izz="0.0035"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0.1 0"/>
      <geometry><cylinder radius="0.05" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="right_lower">
    <inertial>
      <origin xyz="0.03 0 0.09"/>
      <mass value="1.2"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.006" iyz="0.0002" izz="0.0025"/>
    </inertial>
  </link>
  <link name="right_hand">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.3"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0002"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.03"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>

  <joint name="j_a_lift" type="prismatic">
    <parent link="base"/>
    <child link="torso"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.4" effort="500" velocity="0.3"/>
  </joint>
  <joint name="j_b_chest" type="fixed">
    <parent link="torso"/>
    <child link="chest"/>
    <origin xyz="0 0 0.3" rpy="0.1 0 0.05"/>
  </joint>
  <joint name="j_c_left_1" type="revolute">
    <parent link="chest"/>
    <child link="left_upper"/>
    <origin xyz="0 0.2 0.1" rpy="0.3 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="60" velocity="2"/>
  </joint>
  <joint name="j_d_left_2" type="revolute">
    <parent link="left_upper"/>
    <child link="left_lower"/>
    <origin xyz="0 0 0.25"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="40" velocity="2.5"/>
  </joint>
  <joint name="j_e_left_tool" type="fixed">
    <parent link="left_lower"/>
    <child link="left_tool"/>
    <origin xyz="0.01 0 0.22" rpy="0 1.5707963267948966 0"/>
  </joint>
  <joint name="j_f_right_1" type="revolute">
    <parent link="chest"/>
    <child link="right_upper"/>
    <origin xyz="0 -0.2 0.1" rpy="-0.3 0.2 0.1"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-2" upper="2" effort="60" velocity="2"/>
  </joint>
  <joint name="j_g_right_2" type="revolute">
    <parent link="right_upper"/>
    <child link="right_lower"/>
    <origin xyz="0 0.01 0.23" rpy="0 0 0.2"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="2.5" effort="40" velocity="2.5"/>
  </joint>
  <joint name="j_h_right_slide" type="prismatic">
    <parent link="right_lower"/>
    <child link="right_hand"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="0.1" effort="100" velocity="0.5"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- KUKA omniRob: omnidirectional base (planar x, y, theta joints) + LWR 4 arm + Schunk SDH,
     written by mobimo from the numbers in docs/robots.md. Collision/visual geometry: primitives
     (boxes, cylinders, spheres) hugging the links; no meshes. -->
<robot name="omnirob">
  <material name="omnirob_base"><color rgba="0.6 0.6 0.65 1"/></material>
  <material name="lwr_orange"><color rgba="1.0 0.45 0.0 1"/></material>
  <material name="sdh_grey"><color rgba="0.3 0.3 0.3 1"/></material>
  <link name="world"/>
  <link name="base_x_link"/>
  <link name="base_y_link"/>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.3225" rpy="0 0 0"/>
      <mass value="270"/>
      <inertia ixx="19.5212" ixy="0" ixz="0" iyy="41.5449" iyz="0" izz="42.345"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.3225" rpy="0 0 0"/>
      <geometry><box size="1.196 0.672 0.645"/></geometry>
      <material name="omnirob_base"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.3225" rpy="0 0 0"/>
      <geometry><box size="1.196 0.672 0.645"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_0">
    <inertial>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00448504" ixy="0" ixz="0" iyy="0.00448504" iyz="0" izz="0.0049"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05525" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1105"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.05525" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1105"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_1">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.0115588" ixy="0" ixz="0" iyy="0.0115588" iyz="0" izz="0.006615"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.09575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1915"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.09575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1915"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.1915" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1915" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_2">
    <inertial>
      <origin xyz="0 0.1 0" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.0130888" ixy="0" ixz="0" iyy="0.006615" iyz="0" izz="0.0130888"/>
    </inertial>
    <visual>
      <origin xyz="0 0.10425 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.07" length="0.2085"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0.10425 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.07" length="0.2085"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.2085 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0.2085 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_3">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0107026" ixy="0" ixz="0" iyy="0.0107026" iyz="0" izz="0.006125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.09575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1915"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.09575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1915"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.1915" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1915" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_4">
    <inertial>
      <origin xyz="0 -0.1 0" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0121192" ixy="0" ixz="0" iyy="0.006125" iyz="0" izz="0.0121192"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.10425 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.07" length="0.2085"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 -0.10425 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.07" length="0.2085"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 -0.2085 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 -0.2085 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_5">
    <inertial>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.0060823" ixy="0" ixz="0" iyy="0.0060823" iyz="0" izz="0.00338"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.1115"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.05575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.1115"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.1815" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.12"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1815" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_6">
    <inertial>
      <origin xyz="0 0.01 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00096" ixy="0" ixz="0" iyy="0.00144" iyz="0" izz="0.00096"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.0285 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.057"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0.0285 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.057"/></geometry>
    </collision>
  </link>
  <link name="lwr_link_7">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.000107588" ixy="0" ixz="0" iyy="0.000107588" iyz="0" izz="0.0002025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.00975" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.0195"/></geometry>
      <material name="lwr_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.00975" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.0195"/></geometry>
    </collision>
  </link>
  <link name="lwr_flange"/>
  <link name="gripper">
    <inertial>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <mass value="1.95"/>
      <inertia ixx="0.00440375" ixy="0" ixz="0" iyy="0.00440375" iyz="0" izz="0.00197438"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
      <material name="sdh_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.1325" rpy="0 0 0"/>
      <geometry><box size="0.09 0.09 0.025"/></geometry>
      <material name="sdh_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1325" rpy="0 0 0"/>
      <geometry><box size="0.09 0.09 0.025"/></geometry>
    </collision>
  </link>
  <link name="tcp"/>
  <joint name="base_x" type="prismatic">
    <parent link="world"/>
    <child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="1000" velocity="1.4"/>
  </joint>
  <joint name="base_y" type="prismatic">
    <parent link="base_x_link"/>
    <child link="base_y_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-10" upper="10" effort="1000" velocity="1.4"/>
  </joint>
  <joint name="base_theta" type="revolute">
    <parent link="base_y_link"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="1000" velocity="1"/>
  </joint>
  <joint name="lwr_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="lwr_link_0"/>
    <origin xyz="0.42 0.18 0.655" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <joint name="lwr_joint_1" type="revolute">
    <parent link="lwr_link_0"/>
    <child link="lwr_link_1"/>
    <origin xyz="0 0 0.1105" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="176" velocity="1.9634"/>
  </joint>
  <joint name="lwr_joint_2" type="revolute">
    <parent link="lwr_link_1"/>
    <child link="lwr_link_2"/>
    <origin xyz="0 0 0.1915" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943" upper="2.0943" effort="176" velocity="1.9634"/>
  </joint>
  <joint name="lwr_joint_3" type="revolute">
    <parent link="lwr_link_2"/>
    <child link="lwr_link_3"/>
    <origin xyz="0 0.2085 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="100" velocity="1.9634"/>
  </joint>
  <joint name="lwr_joint_4" type="revolute">
    <parent link="lwr_link_3"/>
    <child link="lwr_link_4"/>
    <origin xyz="0 0 0.1915" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943" upper="2.0943" effort="100" velocity="1.9634"/>
  </joint>
  <joint name="lwr_joint_5" type="revolute">
    <parent link="lwr_link_4"/>
    <child link="lwr_link_5"/>
    <origin xyz="0 -0.2085 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="100" velocity="3.1416"/>
  </joint>
  <joint name="lwr_joint_6" type="revolute">
    <parent link="lwr_link_5"/>
    <child link="lwr_link_6"/>
    <origin xyz="0 0 0.1815" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0944" upper="2.0944" effort="38" velocity="1.9634"/>
  </joint>
  <joint name="lwr_joint_7" type="revolute">
    <parent link="lwr_link_6"/>
    <child link="lwr_link_7"/>
    <origin xyz="0 0.057 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="38" velocity="1.9634"/>
  </joint>
  <joint name="lwr_flange_joint" type="fixed">
    <parent link="lwr_link_7"/>
    <child link="lwr_flange"/>
    <origin xyz="0 0 0.0195" rpy="0 0 0"/>
  </joint>
  <joint name="gripper_joint" type="fixed">
    <parent link="lwr_flange"/>
    <child link="gripper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="tcp_joint" type="fixed">
    <parent link="lwr_flange"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- From robot-properties-fingers 2.0.2 (PyPI), robot_properties_fingers/urdf/pro/trifingerpro.urdf, Copyright (c) 2020 Max Planck Gesellschaft, BSD 3-Clause License (LICENSE beside this file). Changed: visual and collision meshes removed; kinematics, limits and primitive geometry unchanged. -->
<robot name="trifingerpro">
  <material name="fingerpro_shell">
    <color rgba="0.804 0.764 0.761 1.0" />
  </material>
  <material name="fingerpro_tip">
    <color rgba="0.33 0.36 0.37 1.0" />
  </material>
  <material name="fingerpro_motor">
    <color rgba="0.17 0.17 0.17 1.0" />
  </material>
  <material name="center_holder_material">
    <color rgba="0.1 0.1 0.1 1.0" />
  </material>
  <link name="base_link">
    <inertial>
      <mass value="0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <link name="upper_holder_link">
    <inertial>
      <mass value="0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <joint name="base_to_upper_holder_joint" type="fixed">
    <parent link="base_link" />
    <child link="upper_holder_link" />
    <origin xyz="0 0 0.29" />
  </joint>
  <link name="finger_base_link_0">
    <inertial>
      <mass value="0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <link name="finger_upper_link_0">
    <inertial>
      <origin rpy="0 0 0" xyz="0.006 0.122 0.000" />
      <mass value="0.26689" />
      <inertia ixx="0.00102362" ixy="0.00000889" ixz="-0.00000019" iyx="0.00000889" iyy="0.00006450" iyz="0.00000106" izx="-0.00000019" izy="0.00000106" izz="0.00102225" />
    </inertial>
  </link>
  <link name="finger_upper_link_visuals_0">
    <inertial>
      <mass value="0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <joint name="finger_upper_visuals_joint_0" type="fixed">
    <parent link="finger_upper_link_0" />
    <child link="finger_upper_link_visuals_0" />
    <origin xyz="0 0 0" />
  </joint>
  <link name="finger_middle_link_0">
    <inertial>
      <origin rpy="0 0 0" xyz="0.03935008 -0.00012438 -0.08666705" />
      <mass value="0.27163" />
      <inertia ixx="0.00094060" ixy="-0.00000046" ixz="-0.00003479" iyx="-0.00000046" iyy="0.00094824" iyz="0.00000164" izx="-0.00003479" izy="0.00000164" izz="0.00007573" />
    </inertial>
  </link>
  <link name="finger_middle_link_visuals_0">
    <inertial>
      <mass value="0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <joint name="finger_middle_visuals_joint_0" type="fixed">
    <parent link="finger_middle_link_0" />
    <child link="finger_middle_link_visuals_0" />
  </joint>
  <link name="finger_lower_link_0">
    <inertial>
      <origin rpy="0 0 0" xyz="0.01632700 -0.00001095 -0.04284052" />
      <mass value="0.05569" />
      <inertia ixx="0.00013626" ixy="0.00000000" ixz="-0.00000662" iyx="0.00000000" iyy="0.00013372" iyz="0.00000004" izx="-0.00000662" izy="0.00000004" izz="0.00000667" />
    </inertial>
  </link>
  <link name="finger_tip_link_0">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.00001194 0.00000000 0.01560060" />
      <mass value="0.0092" />
      <inertia ixx="0.00000155" ixy="0.00000000" ixz="0.00000000" iyx="0.00000000" iyy="0.00000155" iyz="0.00000000" izx="0.00000000" izy="0.00000000" izz="0.00000032" />
    </inertial>
  </link>
  <joint name="finger_lower_to_tip_joint_0" type="fixed">
    <parent link="finger_lower_link_0" />
    <child link="finger_tip_link_0" />
    <origin xyz="0.019 0 -0.16" />
  </joint>
  <joint name="finger_base_to_upper_joint_0" type="revolute">
    <parent link="finger_base_link_0" />
    <child link="finger_upper_link_0" />
    <limit effort="1000" lower="-0.33" upper="1.0" velocity="1000" />
    <axis xyz="0 1 0" />
    <origin rpy="0 0 0" xyz="0 0 0" />
  </joint>
  <joint name="finger_upper_to_middle_joint_0" type="revolute">
    <parent link="finger_upper_link_0" />
    <child link="finger_middle_link_0" />
    <limit effort="1000" lower="0.0" upper="1.57" velocity="1000" />
    <axis xyz="1 0 0" />
    <origin rpy="0 0 0" xyz="0.01685 0.0505 0" />
  </joint>
  <joint name="finger_middle_to_lower_joint_0" type="revolute">
    <parent link="finger_middle_link_0" />
    <child link="finger_lower_link_0" />
    <limit effort="1000" lower="-2.7" upper="0.0" velocity="1000" />
    <axis xyz="1 0 0" />
    <origin rpy="0 0 0" xyz="0.05015 0 -0.16" />
  </joint>
  <link name="finger_base_link_120">
    <inertial>
      <mass value="0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <link name="finger_upper_link_120">
    <inertial>
      <origin rpy="0 0 0" xyz="0.006 0.122 0.000" />
      <mass value="0.26689" />
      <inertia ixx="0.00102362" ixy="0.00000889" ixz="-0.00000019" iyx="0.00000889" iyy="0.00006450" iyz="0.00000106" izx="-0.00000019" izy="0.00000106" izz="0.00102225" />
    </inertial>
  </link>
  <link name="finger_upper_link_visuals_120">
    <inertial>
      <mass value="0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <joint name="finger_upper_visuals_joint_120" type="fixed">
    <parent link="finger_upper_link_120" />
    <child link="finger_upper_link_visuals_120" />
    <origin xyz="0 0 0" />
  </joint>
  <link name="finger_middle_link_120">
    <inertial>
      <origin rpy="0 0 0" xyz="0.03935008 -0.00012438 -0.08666705" />
      <mass value="0.27163" />
      <inertia ixx="0.00094060" ixy="-0.00000046" ixz="-0.00003479" iyx="-0.00000046" iyy="0.00094824" iyz="0.00000164" izx="-0.00003479" izy="0.00000164" izz="0.00007573" />
    </inertial>
  </link>
  <link name="finger_middle_link_visuals_120">
    <inertial>
      <mass value="0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <joint name="finger_middle_visuals_joint_120" type="fixed">
    <parent link="finger_middle_link_120" />
    <child link="finger_middle_link_visuals_120" />
  </joint>
  <link name="finger_lower_link_120">
    <inertial>
      <origin rpy="0 0 0" xyz="0.01632700 -0.00001095 -0.04284052" />
      <mass value="0.05569" />
      <inertia ixx="0.00013626" ixy="0.00000000" ixz="-0.00000662" iyx="0.00000000" iyy="0.00013372" iyz="0.00000004" izx="-0.00000662" izy="0.00000004" izz="0.00000667" />
    </inertial>
  </link>
  <link name="finger_tip_link_120">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.00001194 0.00000000 0.01560060" />
      <mass value="0.0092" />
      <inertia ixx="0.00000155" ixy="0.00000000" ixz="0.00000000" iyx="0.00000000" iyy="0.00000155" iyz="0.00000000" izx="0.00000000" izy="0.00000000" izz="0.00000032" />
    </inertial>
  </link>
  <joint name="finger_lower_to_tip_joint_120" type="fixed">
    <parent link="finger_lower_link_120" />
    <child link="finger_tip_link_120" />
    <origin xyz="0.019 0 -0.16" />
  </joint>
  <joint name="finger_base_to_upper_joint_120" type="revolute">
    <parent link="finger_base_link_120" />
    <child link="finger_upper_link_120" />
    <limit effort="1000" lower="-0.33" upper="1.0" velocity="1000" />
    <axis xyz="0 1 0" />
    <origin rpy="0 0 0" xyz="0 0 0" />
  </joint>
  <joint name="finger_upper_to_middle_joint_120" type="revolute">
    <parent link="finger_upper_link_120" />
    <child link="finger_middle_link_120" />
    <limit effort="1000" lower="0.0" upper="1.57" velocity="1000" />
    <axis xyz="1 0 0" />
    <origin rpy="0 0 0" xyz="0.01685 0.0505 0" />
  </joint>
  <joint name="finger_middle_to_lower_joint_120" type="revolute">
    <parent link="finger_middle_link_120" />
    <child link="finger_lower_link_120" />
    <limit effort="1000" lower="-2.7" upper="0.0" velocity="1000" />
    <axis xyz="1 0 0" />
    <origin rpy="0 0 0" xyz="0.05015 0 -0.16" />
  </joint>
  <link name="finger_base_link_240">
    <inertial>
      <mass value="0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <link name="finger_upper_link_240">
    <inertial>
      <origin rpy="0 0 0" xyz="0.006 0.122 0.000" />
      <mass value="0.26689" />
      <inertia ixx="0.00102362" ixy="0.00000889" ixz="-0.00000019" iyx="0.00000889" iyy="0.00006450" iyz="0.00000106" izx="-0.00000019" izy="0.00000106" izz="0.00102225" />
    </inertial>
  </link>
  <link name="finger_upper_link_visuals_240">
    <inertial>
      <mass value="0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <joint name="finger_upper_visuals_joint_240" type="fixed">
    <parent link="finger_upper_link_240" />
    <child link="finger_upper_link_visuals_240" />
    <origin xyz="0 0 0" />
  </joint>
  <link name="finger_middle_link_240">
    <inertial>
      <origin rpy="0 0 0" xyz="0.03935008 -0.00012438 -0.08666705" />
      <mass value="0.27163" />
      <inertia ixx="0.00094060" ixy="-0.00000046" ixz="-0.00003479" iyx="-0.00000046" iyy="0.00094824" iyz="0.00000164" izx="-0.00003479" izy="0.00000164" izz="0.00007573" />
    </inertial>
  </link>
  <link name="finger_middle_link_visuals_240">
    <inertial>
      <mass value="0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <joint name="finger_middle_visuals_joint_240" type="fixed">
    <parent link="finger_middle_link_240" />
    <child link="finger_middle_link_visuals_240" />
  </joint>
  <link name="finger_lower_link_240">
    <inertial>
      <origin rpy="0 0 0" xyz="0.01632700 -0.00001095 -0.04284052" />
      <mass value="0.05569" />
      <inertia ixx="0.00013626" ixy="0.00000000" ixz="-0.00000662" iyx="0.00000000" iyy="0.00013372" iyz="0.00000004" izx="-0.00000662" izy="0.00000004" izz="0.00000667" />
    </inertial>
  </link>
  <link name="finger_tip_link_240">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.00001194 0.00000000 0.01560060" />
      <mass value="0.0092" />
      <inertia ixx="0.00000155" ixy="0.00000000" ixz="0.00000000" iyx="0.00000000" iyy="0.00000155" iyz="0.00000000" izx="0.00000000" izy="0.00000000" izz="0.00000032" />
    </inertial>
  </link>
  <joint name="finger_lower_to_tip_joint_240" type="fixed">
    <parent link="finger_lower_link_240" />
    <child link="finger_tip_link_240" />
    <origin xyz="0.019 0 -0.16" />
  </joint>
  <joint name="finger_base_to_upper_joint_240" type="revolute">
    <parent link="finger_base_link_240" />
    <child link="finger_upper_link_240" />
    <limit effort="1000" lower="-0.33" upper="1.0" velocity="1000" />
    <axis xyz="0 1 0" />
    <origin rpy="0 0 0" xyz="0 0 0" />
  </joint>
  <joint name="finger_upper_to_middle_joint_240" type="revolute">
    <parent link="finger_upper_link_240" />
    <child link="finger_middle_link_240" />
    <limit effort="1000" lower="0.0" upper="1.57" velocity="1000" />
    <axis xyz="1 0 0" />
    <origin rpy="0 0 0" xyz="0.01685 0.0505 0" />
  </joint>
  <joint name="finger_middle_to_lower_joint_240" type="revolute">
    <parent link="finger_middle_link_240" />
    <child link="finger_lower_link_240" />
    <limit effort="1000" lower="-2.7" upper="0.0" velocity="1000" />
    <axis xyz="1 0 0" />
    <origin rpy="0 0 0" xyz="0.05015 0 -0.16" />
  </joint>
  <joint name="holder_to_finger_0" type="fixed">
    <parent link="upper_holder_link" />
    <child link="finger_base_link_0" />
    <origin rpy="0 0 0.0" xyz="0 0 0" />
  </joint>
  <joint name="holder_to_finger_120" type="fixed">
    <parent link="upper_holder_link" />
    <child link="finger_base_link_120" />
    <origin rpy="0 0 -2.0943951023931953" xyz="0 0 0" />
  </joint>
  <joint name="holder_to_finger_240" type="fixed">
    <parent link="upper_holder_link" />
    <child link="finger_base_link_240" />
    <origin rpy="0 0 -4.1887902047863905" xyz="0 0 0" />
  </joint>
</robot>

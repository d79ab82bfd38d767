<?xml version='1.0' encoding='utf-8'?>
<robot name="two_finger_hand">
  <link name="palm">
    <inertial>
      <origin xyz="0.0 0.0 -0.005" rpy="0.0 -0.0 0.0"/>
      <mass value="0.13392"/>
      <inertia ixx="4.1292000000000004e-05" ixy="0.0" ixz="0.0" iyy="0.00036270000000000003" iyz="0.0" izz="0.00040176"/>
    </inertial>
    <visual name="palm_visual">
      <geometry>
        <box size="0.18 0.06 0.01"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.005" rpy="0.0 -0.0 0.0"/>
      <material name="palm_color">
        <color rgba="0.3 0.3 0.3 1.0"/>
      </material>
    </visual>
    <collision name="palm_collision">
      <geometry>
        <box size="0.18 0.06 0.01"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.005" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="A_link1">
    <inertial>
      <origin xyz="0.0 0.0 0.01" rpy="0.0 -0.0 0.0"/>
      <mass value="0.00498633585977772"/>
      <inertia ixx="2.4599256908236754e-07" ixy="0.0" ixz="0.0" iyy="2.4599256908236754e-07" iyz="0.0" izz="1.5956274751288705e-07"/>
    </inertial>
    <visual name="A_link1_visual">
      <geometry>
        <cylinder radius="0.008" length="0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 0.01" rpy="0.0 -0.0 0.0"/>
      <material name="A_link1_color">
        <color rgba="0.8 0.8 0.8 1.0"/>
      </material>
    </visual>
    <collision name="A_link1_collision">
      <geometry>
        <cylinder radius="0.008" length="0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 0.01" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="A_link2">
    <inertial>
      <origin xyz="0.0 0.0 0.025" rpy="0.0 -0.0 0.0"/>
      <mass value="0.012465839649444302"/>
      <inertia ixx="2.7965033613586723e-06" ixy="0.0" ixz="0.0" iyy="2.7965033613586723e-06" iyz="0.0" izz="3.9890686878221765e-07"/>
    </inertial>
    <visual name="A_link2_visual">
      <geometry>
        <cylinder radius="0.008" length="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 0.025" rpy="0.0 -0.0 0.0"/>
      <material name="A_link2_color">
        <color rgba="0.8 0.8 0.8 1.0"/>
      </material>
    </visual>
    <collision name="A_link2_collision">
      <geometry>
        <cylinder radius="0.008" length="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 0.025" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="A_link3">
    <inertial>
      <origin xyz="0.0 0.0 0.02" rpy="0.0 -0.0 0.0"/>
      <mass value="0.00997267171955544"/>
      <inertia ixx="1.4892523101202792e-06" ixy="0.0" ixz="0.0" iyy="1.4892523101202792e-06" iyz="0.0" izz="3.191254950257741e-07"/>
    </inertial>
    <visual name="A_link3_visual">
      <geometry>
        <cylinder radius="0.008" length="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 0.02" rpy="0.0 -0.0 0.0"/>
      <material name="A_link3_color">
        <color rgba="0.8 0.8 0.8 1.0"/>
      </material>
    </visual>
    <collision name="A_link3_collision">
      <geometry>
        <cylinder radius="0.008" length="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 0.02" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="A_link4">
    <inertial>
      <origin xyz="0.0 0.0 0.015" rpy="0.0 -0.0 0.0"/>
      <mass value="0.00747950378966658"/>
      <inertia ixx="6.806348448596588e-07" ixy="0.0" ixz="0.0" iyy="6.806348448596588e-07" iyz="0.0" izz="2.3934412126933053e-07"/>
    </inertial>
    <visual name="A_link4_visual">
      <geometry>
        <cylinder radius="0.008" length="0.03"/>
      </geometry>
      <origin xyz="0.0 0.0 0.015" rpy="0.0 -0.0 0.0"/>
      <material name="A_link4_color">
        <color rgba="0.8 0.8 0.8 1.0"/>
      </material>
    </visual>
    <collision name="A_link4_collision">
      <geometry>
        <cylinder radius="0.008" length="0.03"/>
      </geometry>
      <origin xyz="0.0 0.0 0.015" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="A_contact">
    <inertial>
      <origin xyz="-0.01 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.005194099853935125"/>
      <inertia ixx="2.0776399415740502e-07" ixy="0.0" ixz="0.0" iyy="2.0776399415740502e-07" iyz="0.0" izz="2.0776399415740502e-07"/>
    </inertial>
    <visual name="A_contact_visual">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="-0.01 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="A_contact_color">
        <color rgba="0.2 0.6 0.9 1.0"/>
      </material>
    </visual>
    <collision name="A_contact_collision">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="-0.01 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="B_link1">
    <inertial>
      <origin xyz="0.0 0.0 0.01" rpy="0.0 -0.0 0.0"/>
      <mass value="0.00498633585977772"/>
      <inertia ixx="2.4599256908236754e-07" ixy="0.0" ixz="0.0" iyy="2.4599256908236754e-07" iyz="0.0" izz="1.5956274751288705e-07"/>
    </inertial>
    <visual name="B_link1_visual">
      <geometry>
        <cylinder radius="0.008" length="0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 0.01" rpy="0.0 -0.0 0.0"/>
      <material name="B_link1_color">
        <color rgba="0.8 0.8 0.8 1.0"/>
      </material>
    </visual>
    <collision name="B_link1_collision">
      <geometry>
        <cylinder radius="0.008" length="0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 0.01" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="B_link2">
    <inertial>
      <origin xyz="0.0 0.0 0.025" rpy="0.0 -0.0 0.0"/>
      <mass value="0.012465839649444302"/>
      <inertia ixx="2.7965033613586723e-06" ixy="0.0" ixz="0.0" iyy="2.7965033613586723e-06" iyz="0.0" izz="3.9890686878221765e-07"/>
    </inertial>
    <visual name="B_link2_visual">
      <geometry>
        <cylinder radius="0.008" length="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 0.025" rpy="0.0 -0.0 0.0"/>
      <material name="B_link2_color">
        <color rgba="0.8 0.8 0.8 1.0"/>
      </material>
    </visual>
    <collision name="B_link2_collision">
      <geometry>
        <cylinder radius="0.008" length="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 0.025" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="B_link3">
    <inertial>
      <origin xyz="0.0 0.0 0.02" rpy="0.0 -0.0 0.0"/>
      <mass value="0.00997267171955544"/>
      <inertia ixx="1.4892523101202792e-06" ixy="0.0" ixz="0.0" iyy="1.4892523101202792e-06" iyz="0.0" izz="3.191254950257741e-07"/>
    </inertial>
    <visual name="B_link3_visual">
      <geometry>
        <cylinder radius="0.008" length="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 0.02" rpy="0.0 -0.0 0.0"/>
      <material name="B_link3_color">
        <color rgba="0.8 0.8 0.8 1.0"/>
      </material>
    </visual>
    <collision name="B_link3_collision">
      <geometry>
        <cylinder radius="0.008" length="0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 0.02" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="B_link4">
    <inertial>
      <origin xyz="0.0 0.0 0.015" rpy="0.0 -0.0 0.0"/>
      <mass value="0.00747950378966658"/>
      <inertia ixx="6.806348448596588e-07" ixy="0.0" ixz="0.0" iyy="6.806348448596588e-07" iyz="0.0" izz="2.3934412126933053e-07"/>
    </inertial>
    <visual name="B_link4_visual">
      <geometry>
        <cylinder radius="0.008" length="0.03"/>
      </geometry>
      <origin xyz="0.0 0.0 0.015" rpy="0.0 -0.0 0.0"/>
      <material name="B_link4_color">
        <color rgba="0.8 0.8 0.8 1.0"/>
      </material>
    </visual>
    <collision name="B_link4_collision">
      <geometry>
        <cylinder radius="0.008" length="0.03"/>
      </geometry>
      <origin xyz="0.0 0.0 0.015" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="B_contact">
    <inertial>
      <origin xyz="-0.01 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.005194099853935125"/>
      <inertia ixx="2.0776399415740502e-07" ixy="0.0" ixz="0.0" iyy="2.0776399415740502e-07" iyz="0.0" izz="2.0776399415740502e-07"/>
    </inertial>
    <visual name="B_contact_visual">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="-0.01 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="B_contact_color">
        <color rgba="0.2 0.6 0.9 1.0"/>
      </material>
    </visual>
    <collision name="B_contact_collision">
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <origin xyz="-0.01 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <joint name="A_joint1" type="revolute">
    <parent link="palm"/>
    <child link="A_link1"/>
    <origin xyz="-0.075 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="1.5" velocity="6.0" lower="-1.0471975511965976" upper="1.0471975511965976"/>
  </joint>
  <joint name="A_joint2" type="revolute">
    <parent link="A_link1"/>
    <child link="A_link2"/>
    <origin xyz="0.0 0.0 0.02" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="1.5" velocity="6.0" lower="-0.7853981633974483" upper="1.5707963267948966"/>
  </joint>
  <joint name="A_joint3" type="revolute">
    <parent link="A_link2"/>
    <child link="A_link3"/>
    <origin xyz="0.0 0.0 0.05" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="1.5" velocity="6.0" lower="-0.3490658503988659" upper="2.0943951023931953"/>
  </joint>
  <joint name="A_joint4" type="revolute">
    <parent link="A_link3"/>
    <child link="A_link4"/>
    <origin xyz="0.0 0.0 0.04" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="1.5" velocity="6.0" lower="-2.0943951023931953" upper="0.3490658503988659"/>
  </joint>
  <joint name="A_contact_joint" type="fixed">
    <parent link="A_link4"/>
    <child link="A_contact"/>
    <origin xyz="0.0 0.0 0.03" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="B_joint1" type="revolute">
    <parent link="palm"/>
    <child link="B_link1"/>
    <origin xyz="0.075 0.0 0.0" rpy="0.0 -0.0 3.141592653589793"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="1.5" velocity="6.0" lower="-1.0471975511965976" upper="1.0471975511965976"/>
  </joint>
  <joint name="B_joint2" type="revolute">
    <parent link="B_link1"/>
    <child link="B_link2"/>
    <origin xyz="0.0 0.0 0.02" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="1.5" velocity="6.0" lower="-0.7853981633974483" upper="1.5707963267948966"/>
  </joint>
  <joint name="B_joint3" type="revolute">
    <parent link="B_link2"/>
    <child link="B_link3"/>
    <origin xyz="0.0 0.0 0.05" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="1.5" velocity="6.0" lower="-0.3490658503988659" upper="2.0943951023931953"/>
  </joint>
  <joint name="B_joint4" type="revolute">
    <parent link="B_link3"/>
    <child link="B_link4"/>
    <origin xyz="0.0 0.0 0.04" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="1.5" velocity="6.0" lower="-2.0943951023931953" upper="0.3490658503988659"/>
  </joint>
  <joint name="B_contact_joint" type="fixed">
    <parent link="B_link4"/>
    <child link="B_contact"/>
    <origin xyz="0.0 0.0 0.03" rpy="0.0 -0.0 0.0"/>
  </joint>
</robot>

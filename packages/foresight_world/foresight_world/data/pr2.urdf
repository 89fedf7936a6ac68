<?xml version="1.0"?>
<robot name="pr2">
  <link name="base_footprint">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <link name="base_link">
    <inertial><mass value="50"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0 0 0.134"/><geometry><box size="0.668 0.668 0.33"/></geometry><material name="m025_025_03_1"><color rgba="0.25 0.25 0.3 1"/></material></visual>
    <collision><origin xyz="0 0 0.134"/><geometry><box size="0.668 0.668 0.33"/></geometry></collision>
    <visual><origin xyz="-0.12 0 0.55"/><geometry><box size="0.3 0.3 0.5"/></geometry><material name="m055_055_06_1"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="-0.12 0 0.55"/><geometry><box size="0.3 0.3 0.5"/></geometry></collision>
  </link>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/>
    <origin xyz="0 0 0.051" rpy="0 0 0"/>
  </joint>
  <link name="torso_lift_link">
    <inertial><mass value="10"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="-0.07 0 0.05"/><geometry><box size="0.3 0.3 0.3"/></geometry><material name="m055_055_06_1"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="-0.07 0 0.05"/><geometry><box size="0.3 0.3 0.3"/></geometry></collision>
  </link>
  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base_link"/><child link="torso_lift_link"/>
    <origin xyz="-0.05 0 0.7397" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0115" upper="0.325" effort="100" velocity="1"/>
  </joint>
  <link name="head_pan_link">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry><material name="m055_055_06_1"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <joint name="head_pan_joint" type="revolute">
    <parent link="torso_lift_link"/><child link="head_pan_link"/>
    <origin xyz="-0.017 0 0.381" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.007" upper="3.007" effort="100" velocity="1"/>
  </joint>
  <link name="head_tilt_link">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.02 0 0.05"/><geometry><box size="0.12 0.3 0.1"/></geometry><material name="m07_02_02_1"><color rgba="0.7 0.2 0.2 1"/></material></visual>
    <collision><origin xyz="0.02 0 0.05"/><geometry><box size="0.12 0.3 0.1"/></geometry></collision>
  </link>
  <joint name="head_tilt_joint" type="revolute">
    <parent link="head_pan_link"/><child link="head_tilt_link"/>
    <origin xyz="0.068 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.471" upper="1.396" effort="100" velocity="1"/>
  </joint>
  <link name="head_mount_kinect_rgb_link">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <joint name="head_mount_kinect_rgb_joint" type="fixed">
    <parent link="head_tilt_link"/><child link="head_mount_kinect_rgb_link"/>
    <origin xyz="0.1 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="r_shoulder_pan_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.2 0.2 0.3"/></geometry><material name="m055_055_06_1"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.2 0.2 0.3"/></geometry></collision>
  </link>
  <joint name="r_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/><child link="r_shoulder_pan_link"/>
    <origin xyz="0 -0.188 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.285" upper="0.714" effort="100" velocity="1"/>
  </joint>
  <link name="r_shoulder_lift_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <joint name="r_shoulder_lift_joint" type="revolute">
    <parent link="r_shoulder_pan_link"/><child link="r_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.524" upper="1.396" effort="100" velocity="1"/>
  </joint>
  <link name="r_upper_arm_roll_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><box size="0.34 0.11 0.11"/></geometry><material name="m055_055_06_1"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0.2 0 0"/><geometry><box size="0.34 0.11 0.11"/></geometry></collision>
  </link>
  <joint name="r_upper_arm_roll_joint" type="revolute">
    <parent link="r_shoulder_lift_link"/><child link="r_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.75" upper="0.65" effort="100" velocity="1"/>
  </joint>
  <link name="r_elbow_flex_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <joint name="r_elbow_flex_joint" type="revolute">
    <parent link="r_upper_arm_roll_link"/><child link="r_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.321" upper="0" effort="100" velocity="1"/>
  </joint>
  <link name="r_forearm_roll_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.17 0 0"/><geometry><box size="0.25 0.09 0.09"/></geometry><material name="m055_055_06_1"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0.17 0 0"/><geometry><box size="0.25 0.09 0.09"/></geometry></collision>
  </link>
  <joint name="r_forearm_roll_joint" type="continuous">
    <parent link="r_elbow_flex_link"/><child link="r_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="r_wrist_flex_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <joint name="r_wrist_flex_joint" type="revolute">
    <parent link="r_forearm_roll_link"/><child link="r_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="0" effort="100" velocity="1"/>
  </joint>
  <link name="r_wrist_roll_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <joint name="r_wrist_roll_joint" type="continuous">
    <parent link="r_wrist_flex_link"/><child link="r_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="r_gripper_palm_link">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.0625 0 0"/><geometry><box size="0.125 0.1 0.05"/></geometry><material name="m025_025_03_1"><color rgba="0.25 0.25 0.3 1"/></material></visual>
    <collision><origin xyz="0.0625 0 0"/><geometry><box size="0.125 0.1 0.05"/></geometry></collision>
  </link>
  <joint name="r_gripper_palm_joint" type="fixed">
    <parent link="r_wrist_roll_link"/><child link="r_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="r_gripper_tool_frame">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <joint name="r_gripper_tool_joint" type="fixed">
    <parent link="r_gripper_palm_link"/><child link="r_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
  <link name="r_gripper_l_finger_link">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.155 0.005 0"/><geometry><box size="0.06 0.01 0.02"/></geometry><material name="m025_025_03_1"><color rgba="0.25 0.25 0.3 1"/></material></visual>
    <collision><origin xyz="0.155 0.005 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></collision>
  </link>
  <joint name="r_gripper_l_finger_joint" type="prismatic">
    <parent link="r_gripper_palm_link"/><child link="r_gripper_l_finger_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.045" effort="100" velocity="1"/>
  </joint>
  <link name="r_gripper_r_finger_link">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.155 -0.005 0"/><geometry><box size="0.06 0.01 0.02"/></geometry><material name="m025_025_03_1"><color rgba="0.25 0.25 0.3 1"/></material></visual>
    <collision><origin xyz="0.155 -0.005 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></collision>
  </link>
  <joint name="r_gripper_r_finger_joint" type="prismatic">
    <parent link="r_gripper_palm_link"/><child link="r_gripper_r_finger_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.045" effort="100" velocity="1"/>
  </joint>
  <link name="l_shoulder_pan_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.2 0.2 0.3"/></geometry><material name="m055_055_06_1"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.2 0.2 0.3"/></geometry></collision>
  </link>
  <joint name="l_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/><child link="l_shoulder_pan_link"/>
    <origin xyz="0 0.188 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.714" upper="2.285" effort="100" velocity="1"/>
  </joint>
  <link name="l_shoulder_lift_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <joint name="l_shoulder_lift_joint" type="revolute">
    <parent link="l_shoulder_pan_link"/><child link="l_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.524" upper="1.396" effort="100" velocity="1"/>
  </joint>
  <link name="l_upper_arm_roll_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><box size="0.34 0.11 0.11"/></geometry><material name="m055_055_06_1"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0.2 0 0"/><geometry><box size="0.34 0.11 0.11"/></geometry></collision>
  </link>
  <joint name="l_upper_arm_roll_joint" type="revolute">
    <parent link="l_shoulder_lift_link"/><child link="l_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.65" upper="3.75" effort="100" velocity="1"/>
  </joint>
  <link name="l_elbow_flex_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <joint name="l_elbow_flex_joint" type="revolute">
    <parent link="l_upper_arm_roll_link"/><child link="l_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.321" upper="0" effort="100" velocity="1"/>
  </joint>
  <link name="l_forearm_roll_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.17 0 0"/><geometry><box size="0.25 0.09 0.09"/></geometry><material name="m055_055_06_1"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0.17 0 0"/><geometry><box size="0.25 0.09 0.09"/></geometry></collision>
  </link>
  <joint name="l_forearm_roll_joint" type="continuous">
    <parent link="l_elbow_flex_link"/><child link="l_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="l_wrist_flex_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <joint name="l_wrist_flex_joint" type="revolute">
    <parent link="l_forearm_roll_link"/><child link="l_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="0" effort="100" velocity="1"/>
  </joint>
  <link name="l_wrist_roll_link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <joint name="l_wrist_roll_joint" type="continuous">
    <parent link="l_wrist_flex_link"/><child link="l_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="l_gripper_palm_link">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.0625 0 0"/><geometry><box size="0.125 0.1 0.05"/></geometry><material name="m025_025_03_1"><color rgba="0.25 0.25 0.3 1"/></material></visual>
    <collision><origin xyz="0.0625 0 0"/><geometry><box size="0.125 0.1 0.05"/></geometry></collision>
  </link>
  <joint name="l_gripper_palm_joint" type="fixed">
    <parent link="l_wrist_roll_link"/><child link="l_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_gripper_tool_frame">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    
  </link>
  <joint name="l_gripper_tool_joint" type="fixed">
    <parent link="l_gripper_palm_link"/><child link="l_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_gripper_l_finger_link">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.155 0.005 0"/><geometry><box size="0.06 0.01 0.02"/></geometry><material name="m025_025_03_1"><color rgba="0.25 0.25 0.3 1"/></material></visual>
    <collision><origin xyz="0.155 0.005 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></collision>
  </link>
  <joint name="l_gripper_l_finger_joint" type="prismatic">
    <parent link="l_gripper_palm_link"/><child link="l_gripper_l_finger_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.045" effort="100" velocity="1"/>
  </joint>
  <link name="l_gripper_r_finger_link">
    <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.155 -0.005 0"/><geometry><box size="0.06 0.01 0.02"/></geometry><material name="m025_025_03_1"><color rgba="0.25 0.25 0.3 1"/></material></visual>
    <collision><origin xyz="0.155 -0.005 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></collision>
  </link>
  <joint name="l_gripper_r_finger_joint" type="prismatic">
    <parent link="l_gripper_palm_link"/><child link="l_gripper_r_finger_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.045" effort="100" velocity="1"/>
  </joint>
</robot>

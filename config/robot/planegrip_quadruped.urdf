<?xml version="1.0"?>
<!-- The quadruped tracked robot of Fujita and Aimi (Section 5.1), as planegrip models it.
     Body 390 x 420 x 170 mm on two tracks; four 4-DOF legs (hip yaw, shoulder pitch, elbow
     pitch, wrist yaw; a parallelogram linkage keeps the wrist level, written as two mimic
     joints); hands on the front two; the depth sensor 170 mm ahead of the body centre,
     163 mm above the floor, pitched 10 deg down. The paper gives no link lengths, joint
     limits or leg mounts: the legs hinge on brackets at the top of the body, 50 mm outside
     its sides (hips at x +-150, y +-260, z 195 mm); upper arm and forearm 120 mm; hands
     100 mm long. Chosen so that its Section 6.1 grip comes out as reported (455 mm from Q,
     paper 457.2) while the mission, which plans the hands to reach 40 mm past each face,
     grips boxes 180 to 500 mm wide and the hexagonal prism with the arms clear of their
     corners (docs/robot.md). base_link is frame B: the centre of
     the body on the floor plane, X forward, Y left, Z up. -->
<robot name="planegrip_quadruped">
  <link name="base_link"/>
  <link name="body">
    <visual><geometry><box size="0.390 0.420 0.170"/></geometry></visual>
    <collision><geometry><box size="0.390 0.420 0.170"/></geometry></collision>
  </link>
  <joint name="body_mount" type="fixed">
    <parent link="base_link"/><child link="body"/>
    <origin xyz="0 0 0.110" rpy="0 0 0"/>
  </joint>
  <link name="left_track">
    <visual><geometry><box size="0.450 0.050 0.080"/></geometry></visual>
  </link>
  <joint name="left_track_mount" type="fixed">
    <parent link="base_link"/><child link="left_track"/>
    <origin xyz="0 0.185 0.040" rpy="0 0 0"/>
  </joint>
  <link name="right_track">
    <visual><geometry><box size="0.450 0.050 0.080"/></geometry></visual>
  </link>
  <joint name="right_track_mount" type="fixed">
    <parent link="base_link"/><child link="right_track"/>
    <origin xyz="0 -0.185 0.040" rpy="0 0 0"/>
  </joint>
  <!-- leg fl -->
  <link name="fl_hip"/>
  <link name="fl_upper_arm">
    <visual><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.030 0.030"/></geometry></visual>
    <collision><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.030 0.030"/></geometry></collision>
  </link>
  <link name="fl_forearm">
    <visual><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.025 0.025"/></geometry></visual>
    <collision><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.025 0.025"/></geometry></collision>
  </link>
  <link name="fl_wrist_a"/>
  <link name="fl_wrist_b"/>
  <link name="fl_hand">
    <visual><origin xyz="0.05 0 0"/><geometry><box size="0.10 0.050 0.040"/></geometry></visual>
    <collision><origin xyz="0.05 0 0"/><geometry><box size="0.10 0.050 0.040"/></geometry></collision>
  </link>
  <link name="fl_hand_tip"/>
  <joint name="fl_hip_yaw" type="revolute">
    <parent link="base_link"/><child link="fl_hip"/>
    <origin xyz="0.15 0.26 0.195" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" effort="20" velocity="2"/>
  </joint>
  <joint name="fl_shoulder_pitch" type="revolute">
    <parent link="fl_hip"/><child link="fl_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="20" velocity="2"/>
  </joint>
  <joint name="fl_elbow_pitch" type="revolute">
    <parent link="fl_upper_arm"/><child link="fl_forearm"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.6180" upper="2.6180" effort="20" velocity="2"/>
  </joint>
  <joint name="fl_wrist_level_a" type="revolute">
    <parent link="fl_forearm"/><child link="fl_wrist_a"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="2"/>
    <mimic joint="fl_shoulder_pitch" multiplier="-1" offset="0"/>
  </joint>
  <joint name="fl_wrist_level_b" type="revolute">
    <parent link="fl_wrist_a"/><child link="fl_wrist_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="2"/>
    <mimic joint="fl_elbow_pitch" multiplier="-1" offset="0"/>
  </joint>
  <joint name="fl_wrist_yaw" type="revolute">
    <parent link="fl_wrist_b"/><child link="fl_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.3562" upper="2.3562" effort="20" velocity="2"/>
  </joint>
  <joint name="fl_tip" type="fixed">
    <parent link="fl_hand"/><child link="fl_hand_tip"/>
    <origin xyz="0.10 0 0" rpy="0 0 0"/>
  </joint>
  <!-- leg fr -->
  <link name="fr_hip"/>
  <link name="fr_upper_arm">
    <visual><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.030 0.030"/></geometry></visual>
    <collision><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.030 0.030"/></geometry></collision>
  </link>
  <link name="fr_forearm">
    <visual><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.025 0.025"/></geometry></visual>
    <collision><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.025 0.025"/></geometry></collision>
  </link>
  <link name="fr_wrist_a"/>
  <link name="fr_wrist_b"/>
  <link name="fr_hand">
    <visual><origin xyz="0.05 0 0"/><geometry><box size="0.10 0.050 0.040"/></geometry></visual>
    <collision><origin xyz="0.05 0 0"/><geometry><box size="0.10 0.050 0.040"/></geometry></collision>
  </link>
  <link name="fr_hand_tip"/>
  <joint name="fr_hip_yaw" type="revolute">
    <parent link="base_link"/><child link="fr_hip"/>
    <origin xyz="0.15 -0.26 0.195" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" effort="20" velocity="2"/>
  </joint>
  <joint name="fr_shoulder_pitch" type="revolute">
    <parent link="fr_hip"/><child link="fr_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="20" velocity="2"/>
  </joint>
  <joint name="fr_elbow_pitch" type="revolute">
    <parent link="fr_upper_arm"/><child link="fr_forearm"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.6180" upper="2.6180" effort="20" velocity="2"/>
  </joint>
  <joint name="fr_wrist_level_a" type="revolute">
    <parent link="fr_forearm"/><child link="fr_wrist_a"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="2"/>
    <mimic joint="fr_shoulder_pitch" multiplier="-1" offset="0"/>
  </joint>
  <joint name="fr_wrist_level_b" type="revolute">
    <parent link="fr_wrist_a"/><child link="fr_wrist_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="2"/>
    <mimic joint="fr_elbow_pitch" multiplier="-1" offset="0"/>
  </joint>
  <joint name="fr_wrist_yaw" type="revolute">
    <parent link="fr_wrist_b"/><child link="fr_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.3562" upper="2.3562" effort="20" velocity="2"/>
  </joint>
  <joint name="fr_tip" type="fixed">
    <parent link="fr_hand"/><child link="fr_hand_tip"/>
    <origin xyz="0.10 0 0" rpy="0 0 0"/>
  </joint>
  <!-- leg hl -->
  <link name="hl_hip"/>
  <link name="hl_upper_arm">
    <visual><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.030 0.030"/></geometry></visual>
    <collision><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.030 0.030"/></geometry></collision>
  </link>
  <link name="hl_forearm">
    <visual><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.025 0.025"/></geometry></visual>
    <collision><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.025 0.025"/></geometry></collision>
  </link>
  <link name="hl_wrist_a"/>
  <link name="hl_wrist_b"/>
  <link name="hl_ankle">
    <visual><origin xyz="0.015 0 0"/><geometry><box size="0.03 0.050 0.040"/></geometry></visual>
    <collision><origin xyz="0.015 0 0"/><geometry><box size="0.03 0.050 0.040"/></geometry></collision>
  </link>
  <link name="hl_foot"/>
  <joint name="hl_hip_yaw" type="revolute">
    <parent link="base_link"/><child link="hl_hip"/>
    <origin xyz="-0.15 0.26 0.195" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" effort="20" velocity="2"/>
  </joint>
  <joint name="hl_shoulder_pitch" type="revolute">
    <parent link="hl_hip"/><child link="hl_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="20" velocity="2"/>
  </joint>
  <joint name="hl_elbow_pitch" type="revolute">
    <parent link="hl_upper_arm"/><child link="hl_forearm"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.6180" upper="2.6180" effort="20" velocity="2"/>
  </joint>
  <joint name="hl_wrist_level_a" type="revolute">
    <parent link="hl_forearm"/><child link="hl_wrist_a"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="2"/>
    <mimic joint="hl_shoulder_pitch" multiplier="-1" offset="0"/>
  </joint>
  <joint name="hl_wrist_level_b" type="revolute">
    <parent link="hl_wrist_a"/><child link="hl_wrist_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="2"/>
    <mimic joint="hl_elbow_pitch" multiplier="-1" offset="0"/>
  </joint>
  <joint name="hl_wrist_yaw" type="revolute">
    <parent link="hl_wrist_b"/><child link="hl_ankle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.3562" upper="2.3562" effort="20" velocity="2"/>
  </joint>
  <joint name="hl_tip" type="fixed">
    <parent link="hl_ankle"/><child link="hl_foot"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
  </joint>
  <!-- leg hr -->
  <link name="hr_hip"/>
  <link name="hr_upper_arm">
    <visual><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.030 0.030"/></geometry></visual>
    <collision><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.030 0.030"/></geometry></collision>
  </link>
  <link name="hr_forearm">
    <visual><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.025 0.025"/></geometry></visual>
    <collision><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.025 0.025"/></geometry></collision>
  </link>
  <link name="hr_wrist_a"/>
  <link name="hr_wrist_b"/>
  <link name="hr_ankle">
    <visual><origin xyz="0.015 0 0"/><geometry><box size="0.03 0.050 0.040"/></geometry></visual>
    <collision><origin xyz="0.015 0 0"/><geometry><box size="0.03 0.050 0.040"/></geometry></collision>
  </link>
  <link name="hr_foot"/>
  <joint name="hr_hip_yaw" type="revolute">
    <parent link="base_link"/><child link="hr_hip"/>
    <origin xyz="-0.15 -0.26 0.195" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" effort="20" velocity="2"/>
  </joint>
  <joint name="hr_shoulder_pitch" type="revolute">
    <parent link="hr_hip"/><child link="hr_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="20" velocity="2"/>
  </joint>
  <joint name="hr_elbow_pitch" type="revolute">
    <parent link="hr_upper_arm"/><child link="hr_forearm"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.6180" upper="2.6180" effort="20" velocity="2"/>
  </joint>
  <joint name="hr_wrist_level_a" type="revolute">
    <parent link="hr_forearm"/><child link="hr_wrist_a"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="2"/>
    <mimic joint="hr_shoulder_pitch" multiplier="-1" offset="0"/>
  </joint>
  <joint name="hr_wrist_level_b" type="revolute">
    <parent link="hr_wrist_a"/><child link="hr_wrist_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="20" velocity="2"/>
    <mimic joint="hr_elbow_pitch" multiplier="-1" offset="0"/>
  </joint>
  <joint name="hr_wrist_yaw" type="revolute">
    <parent link="hr_wrist_b"/><child link="hr_ankle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.3562" upper="2.3562" effort="20" velocity="2"/>
  </joint>
  <joint name="hr_tip" type="fixed">
    <parent link="hr_ankle"/><child link="hr_foot"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
  </joint>
  <!-- The depth sensor: 170 mm ahead, 163 mm up, pitched 10 deg down (+Y rotation tips X
       down); depth_camera_optical is the camera frame C (X right, Y down, Z forward). -->
  <link name="depth_camera"/>
  <link name="depth_camera_optical"/>
  <joint name="depth_camera_mount" type="fixed">
    <parent link="base_link"/><child link="depth_camera"/>
    <origin xyz="0.170 0 0.163" rpy="0 0.174533 0"/>
  </joint>
  <joint name="depth_camera_optical_frame" type="fixed">
    <parent link="depth_camera"/><child link="depth_camera_optical"/>
    <origin xyz="0 0 0" rpy="-1.570796 0 -1.570796"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- ABB YuMi (IRB 14000), both 7-DOF arms, grippers as rigid bodies, body welded to the world.
     Source of every number: models/yumi/README.md. Kinematics: OrebroUniversity/yumi (K);
     link inertias: hwaxxer/det2stoc re-expressed in these frames (I, estimates);
     gripper: ABB tooldata, servo-only variant (G); efforts: our estimates (2 x static gravity
     torque at rated payload, rounded up to 0.5 N m, floor 1 N m). Payload links carry mass 0;
     set the payload at run time (psm::model::Payload), never by editing this file.
     The MJCF beside this file is generated from it by the gen-mjcf binary. -->
<robot name="yumi">
  <link name="world"/>
  <joint name="world_joint" type="fixed"><parent link="world"/><child link="yumi_base_link"/><origin xyz="0 0 0.1" rpy="0 0 0"/></joint>
  <link name="yumi_base_link"/>
  <joint name="yumi_base_link_to_body" type="fixed"><parent link="yumi_base_link"/><child link="yumi_body"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <!-- Body: placeholder inertia (welded to the world, so it never enters the dynamics):
       ABB 38 kg robot less two 8.3 kg arms, as a 0.3 x 0.4 x 0.5 m box. -->
  <link name="yumi_body"><inertial><origin xyz="-0.05 0 0.2" rpy="0 0 0"/><mass value="21.4"/><inertia ixx="0.7311667" iyy="0.6063333" izz="0.4458333" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <!-- Right arm: kinematic order joint_1, 2, 7, 3, 4, 5, 6 -->
  <joint name="yumi_joint_1_r" type="revolute"><parent link="yumi_body"/><child link="yumi_link_1_r"/><origin xyz="0.05355 -0.0725 0.41492" rpy="-0.9795 -0.5682 -2.3155"/><axis xyz="0 0 1"/><limit lower="-2.94088" upper="2.94088" effort="45.5" velocity="3.141593"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_1_r"><inertial><origin xyz="0.01312 -0.017933 0.05098" rpy="0 0 0"/><mass value="1.68708"/><inertia ixx="0.0054982" iyy="0.0054638" izz="0.0034167" ixy="0.0003215" ixz="-0.0008391" iyz="0.001113"/></inertial></link>
  <joint name="yumi_joint_2_r" type="revolute"><parent link="yumi_link_1_r"/><child link="yumi_link_2_r"/><origin xyz="0.03 0.0 0.1" rpy="1.5707963267948966 0.0 0.0"/><axis xyz="0 0 1"/><limit lower="-2.504547" upper="0.759218" effort="47.0" velocity="3.141593"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_2_r"><inertial><origin xyz="-0.01493 0.066512 -0.014831" rpy="0 0 0"/><mass value="2.25414"/><inertia ixx="0.010969" iyy="0.004408" izz="0.010781" ixy="0.00147" ixz="0.0002636" iyz="-0.00135"/></inertial></link>
  <joint name="yumi_joint_7_r" type="revolute"><parent link="yumi_link_2_r"/><child link="yumi_link_3_r"/><origin xyz="-0.03 0.17283 0.0" rpy="-1.5707963267948966 0.0 0.0"/><axis xyz="0 0 1"/><limit lower="-2.94088" upper="2.94088" effort="21.0" velocity="3.141593"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_3_r"><inertial><origin xyz="-0.019764 -0.019575 0.043515" rpy="0 0 0"/><mass value="1.17909"/><inertia ixx="0.0030265" iyy="0.0031912" izz="0.0020561" ixy="-0.0003503" ixz="0.0006845" iyz="0.0006607"/></inertial></link>
  <joint name="yumi_joint_3_r" type="revolute"><parent link="yumi_link_3_r"/><child link="yumi_link_4_r"/><origin xyz="-0.04188 0.0 0.07873" rpy="1.5707963267948966 -1.5707963267948966 0.0"/><axis xyz="0 0 1"/><limit lower="-2.155482" upper="1.396263" effort="17.0" velocity="3.141593"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_4_r"><inertial><origin xyz="0.019676 0.05714 -0.013909" rpy="0 0 0"/><mass value="1.83037"/><inertia ixx="0.0077475" iyy="0.0033041" izz="0.0077226" ixy="-0.001441" ixz="-0.0003148" iyz="-0.0009661"/></inertial></link>
  <joint name="yumi_joint_4_r" type="revolute"><parent link="yumi_link_4_r"/><child link="yumi_link_5_r"/><origin xyz="0.0405 0.16461 0.0" rpy="-1.5707963267948966 0.0 0.0"/><axis xyz="0 0 1"/><limit lower="-5.061455" upper="5.061455" effort="3.5" velocity="6.981317"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_5_r"><inertial><origin xyz="-0.009199 -0.020472 0.044489" rpy="0 0 0"/><mass value="0.68372"/><inertia ixx="0.0015626" iyy="0.0014541" izz="0.00078515" ixy="-9.538e-05" ixz="0.0002484" iyz="0.0004393"/></inertial></link>
  <joint name="yumi_joint_5_r" type="revolute"><parent link="yumi_link_5_r"/><child link="yumi_link_6_r"/><origin xyz="-0.027 0.0 0.10039" rpy="1.5707963267948966 0.0 0.0"/><axis xyz="0 0 1"/><limit lower="-1.53589" upper="2.408554" effort="2.5" velocity="6.981317"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_6_r"><inertial><origin xyz="0.012329 -0.012216 -0.007428" rpy="0 0 0"/><mass value="0.627544"/><inertia ixx="0.00078545" iyy="0.00078671" izz="0.00073731" ixy="-5.867e-06" ixz="-2.409e-05" iyz="2.173e-05"/></inertial></link>
  <joint name="yumi_joint_6_r" type="revolute"><parent link="yumi_link_6_r"/><child link="yumi_link_7_r"/><origin xyz="0.027 0.029 0.0" rpy="-1.5707963267948966 0.0 0.0"/><axis xyz="0 0 1"/><limit lower="-3.996804" upper="3.996804" effort="1.0" velocity="6.981317"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_7_r"><inertial><origin xyz="0.000127 -0.000305 -0.007013" rpy="0 0 0"/><mass value="0.0748575"/><inertia ixx="2.1267e-05" iyy="2.0904e-05" izz="2.5923e-05" ixy="4.6e-08" ixz="-1.2e-08" iyz="5.749e-07"/></inertial></link>
  <joint name="yumi_link_7_r_to_gripper_r_base" type="fixed"><parent link="yumi_link_7_r"/><child link="gripper_r_base"/><origin xyz="0 0 0.007" rpy="0 0 3.141592653589793"/></joint>
  <!-- ABB tooldata, servo gripper only: 0.230 kg, COG (8.2, 11.7, 52.0) mm, principal inertia in the mount frame -->
  <link name="gripper_r_base"><inertial><origin xyz="0.0082 0.0117 0.052" rpy="0 0 0"/><mass value="0.23"/><inertia ixx="0.00021" iyy="0.00024" izz="0.00009" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <!-- Held payload, between the fingers (0.0837 m above the gripper base). Mass 0 here; set at run time.
       Its visual box (edge 0.06 m, the default payload sphere's diameter) is drawn only, never collides. -->
  <joint name="gripper_r_to_payload_r" type="fixed"><parent link="gripper_r_base"/><child link="payload_r"/><origin xyz="0 0 0.0837" rpy="0 0 0"/></joint>
  <link name="payload_r"><visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry><material name="payload"><color rgba="0.85 0.55 0.2 1"/></material></visual></link>
  <!-- Left arm: kinematic order joint_1, 2, 7, 3, 4, 5, 6 -->
  <joint name="yumi_joint_1_l" type="revolute"><parent link="yumi_body"/><child link="yumi_link_1_l"/><origin xyz="0.05355 0.0725 0.41492" rpy="0.9781 -0.5716 2.318"/><axis xyz="0 0 1"/><limit lower="-2.94088" upper="2.94088" effort="45.5" velocity="3.141593"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_1_l"><inertial><origin xyz="0.013084 -0.01797 0.050973" rpy="0 0 0"/><mass value="1.68707"/><inertia ixx="0.0054996" iyy="0.0054622" izz="0.0034168" ixy="0.0003215" ixz="-0.0008365" iyz="0.001115"/></inertial></link>
  <joint name="yumi_joint_2_l" type="revolute"><parent link="yumi_link_1_l"/><child link="yumi_link_2_l"/><origin xyz="0.03 0.0 0.1" rpy="1.5707963267948966 0.0 0.0"/><axis xyz="0 0 1"/><limit lower="-2.504547" upper="0.759218" effort="47.0" velocity="3.141593"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_2_l"><inertial><origin xyz="-0.014821 0.066451 -0.014793" rpy="0 0 0"/><mass value="2.25401"/><inertia ixx="0.010966" iyy="0.0044071" izz="0.010782" ixy="0.001472" ixz="0.0002637" iyz="-0.001346"/></inertial></link>
  <joint name="yumi_joint_7_l" type="revolute"><parent link="yumi_link_2_l"/><child link="yumi_link_3_l"/><origin xyz="-0.03 0.17283 0.0" rpy="-1.5707963267948966 0.0 0.0"/><axis xyz="0 0 1"/><limit lower="-2.94088" upper="2.94088" effort="21.0" velocity="3.141593"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_3_l"><inertial><origin xyz="-0.019955 -0.019757 0.045189" rpy="0 0 0"/><mass value="1.14796"/><inertia ixx="0.002835" iyy="0.0030012" izz="0.0020095" ixy="-0.0003387" ixz="0.0006559" iyz="0.0006265"/></inertial></link>
  <joint name="yumi_joint_3_l" type="revolute"><parent link="yumi_link_3_l"/><child link="yumi_link_4_l"/><origin xyz="-0.04188 0.0 0.07873" rpy="1.5707963267948966 -1.5707963267948966 0.0"/><axis xyz="0 0 1"/><limit lower="-2.155482" upper="1.396263" effort="17.0" velocity="3.141593"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_4_l"><inertial><origin xyz="0.019651 0.057018 -0.014196" rpy="0 0 0"/><mass value="1.83034"/><inertia ixx="0.0077469" iyy="0.0032992" izz="0.0077278" ixy="-0.001442" ixz="-0.000311" iyz="-0.0009538"/></inertial></link>
  <joint name="yumi_joint_4_l" type="revolute"><parent link="yumi_link_4_l"/><child link="yumi_link_5_l"/><origin xyz="0.0405 0.16461 0.0" rpy="-1.5707963267948966 0.0 0.0"/><axis xyz="0 0 1"/><limit lower="-5.061455" upper="5.061455" effort="3.5" velocity="6.981317"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_5_l"><inertial><origin xyz="-0.009162 -0.019777 0.044485" rpy="0 0 0"/><mass value="0.683703"/><inertia ixx="0.0015627" iyy="0.0014564" izz="0.00078267" ixy="-9.466e-05" ixz="0.0002486" iyz="0.0004375"/></inertial></link>
  <joint name="yumi_joint_5_l" type="revolute"><parent link="yumi_link_5_l"/><child link="yumi_link_6_l"/><origin xyz="-0.027 0.0 0.10039" rpy="1.5707963267948966 0.0 0.0"/><axis xyz="0 0 1"/><limit lower="-1.53589" upper="2.408554" effort="2.5" velocity="6.981317"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_6_l"><inertial><origin xyz="0.01249 -0.012345 -0.009804" rpy="0 0 0"/><mass value="0.606118"/><inertia ixx="0.00072921" iyy="0.00073022" izz="0.00071946" ixy="-5.643e-06" ixz="-2.86e-05" iyz="2.485e-05"/></inertial></link>
  <joint name="yumi_joint_6_l" type="revolute"><parent link="yumi_link_6_l"/><child link="yumi_link_7_l"/><origin xyz="0.027 0.029 0.0" rpy="-1.5707963267948966 0.0 0.0"/><axis xyz="0 0 1"/><limit lower="-3.996804" upper="3.996804" effort="1.0" velocity="6.981317"/><dynamics damping="0" friction="0"/></joint>
  <link name="yumi_link_7_l"><inertial><origin xyz="0.000195 0.000544 -0.006564" rpy="0 0 0"/><mass value="0.0721865"/><inertia ixx="2.0113e-05" iyy="1.9716e-05" izz="2.3957e-05" ixy="6.69e-08" ixz="-5.66e-09" iyz="5.81e-07"/></inertial></link>
  <joint name="yumi_link_7_l_to_gripper_l_base" type="fixed"><parent link="yumi_link_7_l"/><child link="gripper_l_base"/><origin xyz="0 0 0.007" rpy="0 0 3.141592653589793"/></joint>
  <!-- ABB tooldata, servo gripper only: 0.230 kg, COG (8.2, 11.7, 52.0) mm, principal inertia in the mount frame -->
  <link name="gripper_l_base"><inertial><origin xyz="0.0082 0.0117 0.052" rpy="0 0 0"/><mass value="0.23"/><inertia ixx="0.00021" iyy="0.00024" izz="0.00009" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <!-- Held payload, between the fingers (0.0837 m above the gripper base). Mass 0 here; set at run time.
       Its visual box (edge 0.06 m, the default payload sphere's diameter) is drawn only, never collides. -->
  <joint name="gripper_l_to_payload_l" type="fixed"><parent link="gripper_l_base"/><child link="payload_l"/><origin xyz="0 0 0.0837" rpy="0 0 0"/></joint>
  <link name="payload_l"><visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry><material name="payload"><color rgba="0.85 0.55 0.2 1"/></material></visual></link>
</robot>

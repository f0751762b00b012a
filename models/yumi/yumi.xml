<!-- Generated from yumi.urdf by `cargo run --release --bin gen-mjcf`; do not edit.
     The URDF is the source of truth; models/yumi/README.md gives every number's provenance. -->
<mujoco model="yumi">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81"/>
  <visual><global offwidth="1280" offheight="960"/></visual>
  <default><geom rgba="0.75 0.75 0.8 1"/></default>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="2 2 0.05" rgba="0.3 0.35 0.4 1" contype="0" conaffinity="0"/>
    <body name="yumi_base_link" pos="0.0 0.0 0.1" quat="1.0 0.0 0.0 0.0">
      <body name="yumi_body" pos="0.0 0.0 0.0" quat="1.0 0.0 0.0 0.0">
        <inertial pos="-0.05 0.0 0.2" mass="21.4" fullinertia="0.7311667 0.6063333 0.4458333 0.0 0.0 0.0"/>
        <geom name="yumi_body_capsule0" type="capsule" fromto="0 0 0 0.05355 -0.0725 0.41492" size="0.035" contype="1" conaffinity="2147483646"/>
        <geom name="yumi_body_capsule1" type="capsule" fromto="0 0 0 0.05355 0.0725 0.41492" size="0.035" contype="1" conaffinity="2147483646"/>
        <body name="yumi_link_1_r" pos="0.05355 -0.0725 0.41492" quat="-0.21925457634717457 0.4077963603936712 -0.31428982822327584 0.828765022835713">
          <joint name="yumi_joint_1_r" type="hinge" axis="0.0 0.0 1.0" range="-2.94088 2.94088" damping="0.0" armature="0.0"/>
          <inertial pos="0.01312 -0.017933 0.05098" mass="1.68708" fullinertia="0.0054982 0.0054638 0.0034167 0.0003215 -0.0008391 0.001113"/>
          <geom name="yumi_link_1_r_capsule0" type="capsule" fromto="0 0 0 0.03 0.0 0.1" size="0.035" contype="2" conaffinity="2147483645"/>
          <body name="yumi_link_2_r" pos="0.03 0.0 0.1" quat="0.7071067811865476 0.7071067811865475 0.0 0.0">
            <joint name="yumi_joint_2_r" type="hinge" axis="0.0 0.0 1.0" range="-2.504547 0.759218" damping="0.0" armature="0.0"/>
            <inertial pos="-0.01493 0.066512 -0.014831" mass="2.25414" fullinertia="0.010969 0.004408 0.010781 0.00147 0.0002636 -0.00135"/>
            <geom name="yumi_link_2_r_capsule0" type="capsule" fromto="0 0 0 -0.03 0.17283 0.0" size="0.035" contype="2" conaffinity="2147483645"/>
            <body name="yumi_link_3_r" pos="-0.03 0.17283 0.0" quat="0.7071067811865476 -0.7071067811865475 0.0 0.0">
              <joint name="yumi_joint_7_r" type="hinge" axis="0.0 0.0 1.0" range="-2.94088 2.94088" damping="0.0" armature="0.0"/>
              <inertial pos="-0.019764 -0.019575 0.043515" mass="1.17909" fullinertia="0.0030265 0.0031912 0.0020561 -0.0003503 0.0006845 0.0006607"/>
              <geom name="yumi_link_3_r_capsule0" type="capsule" fromto="0 0 0 -0.04188 0.0 0.07873" size="0.035" contype="2" conaffinity="2147483645"/>
              <body name="yumi_link_4_r" pos="-0.04188 0.0 0.07873" quat="0.5 0.5 -0.5 0.5">
                <joint name="yumi_joint_3_r" type="hinge" axis="0.0 0.0 1.0" range="-2.155482 1.396263" damping="0.0" armature="0.0"/>
                <inertial pos="0.019676 0.05714 -0.013909" mass="1.83037" fullinertia="0.0077475 0.0033041 0.0077226 -0.001441 -0.0003148 -0.0009661"/>
                <geom name="yumi_link_4_r_capsule0" type="capsule" fromto="0 0 0 0.0405 0.16461 0.0" size="0.035" contype="2" conaffinity="2147483645"/>
                <body name="yumi_link_5_r" pos="0.0405 0.16461 0.0" quat="0.7071067811865476 -0.7071067811865475 0.0 0.0">
                  <joint name="yumi_joint_4_r" type="hinge" axis="0.0 0.0 1.0" range="-5.061455 5.061455" damping="0.0" armature="0.0"/>
                  <inertial pos="-0.009199 -0.020472 0.044489" mass="0.68372" fullinertia="0.0015626 0.0014541 0.00078515 -9.538e-5 0.0002484 0.0004393"/>
                  <geom name="yumi_link_5_r_capsule0" type="capsule" fromto="0 0 0 -0.027 0.0 0.10039" size="0.035" contype="2" conaffinity="2147483645"/>
                  <body name="yumi_link_6_r" pos="-0.027 0.0 0.10039" quat="0.7071067811865476 0.7071067811865475 0.0 0.0">
                    <joint name="yumi_joint_5_r" type="hinge" axis="0.0 0.0 1.0" range="-1.53589 2.408554" damping="0.0" armature="0.0"/>
                    <inertial pos="0.012329 -0.012216 -0.007428" mass="0.627544" fullinertia="0.00078545 0.00078671 0.00073731 -5.867e-6 -2.409e-5 2.173e-5"/>
                    <geom name="yumi_link_6_r_capsule0" type="capsule" fromto="0 0 0 0.027 0.029 0.0" size="0.035" contype="2" conaffinity="2147483645"/>
                    <body name="yumi_link_7_r" pos="0.027 0.029 0.0" quat="0.7071067811865476 -0.7071067811865475 0.0 0.0">
                      <joint name="yumi_joint_6_r" type="hinge" axis="0.0 0.0 1.0" range="-3.996804 3.996804" damping="0.0" armature="0.0"/>
                      <inertial pos="0.000127 -0.000305 -0.007013" mass="0.0748575" fullinertia="2.1267e-5 2.0904e-5 2.5923e-5 4.6e-8 -1.2e-8 5.749e-7"/>
                      <body name="gripper_r_base" pos="0.0 0.0 0.007" quat="6.123233995736766e-17 0.0 0.0 1.0">
                        <inertial pos="0.0082 0.0117 0.052" mass="0.23" fullinertia="0.00021 0.00024 9e-5 0.0 0.0 0.0"/>
                        <geom name="gripper_r_base_capsule0" type="capsule" fromto="0 0 0 0.0 0.0 0.0837" size="0.035" contype="2" conaffinity="2147483645"/>
                        <body name="payload_r" pos="0.0 0.0 0.0837" quat="1.0 0.0 0.0 0.0">
                          <geom name="payload_r_visual0" type="box" size="0.03 0.03 0.03" pos="0.0 0.0 0.0" quat="1.0 0.0 0.0 0.0" rgba="0.85 0.55 0.2 1.0" group="1" contype="0" conaffinity="0"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
        <body name="yumi_link_1_l" pos="0.05355 0.0725 0.41492" quat="0.21763235981918536 0.4084802801066556 0.3134367343687633 0.8291787685847763">
          <joint name="yumi_joint_1_l" type="hinge" axis="0.0 0.0 1.0" range="-2.94088 2.94088" damping="0.0" armature="0.0"/>
          <inertial pos="0.013084 -0.01797 0.050973" mass="1.68707" fullinertia="0.0054996 0.0054622 0.0034168 0.0003215 -0.0008365 0.001115"/>
          <geom name="yumi_link_1_l_capsule0" type="capsule" fromto="0 0 0 0.03 0.0 0.1" size="0.035" contype="4" conaffinity="2147483643"/>
          <body name="yumi_link_2_l" pos="0.03 0.0 0.1" quat="0.7071067811865476 0.7071067811865475 0.0 0.0">
            <joint name="yumi_joint_2_l" type="hinge" axis="0.0 0.0 1.0" range="-2.504547 0.759218" damping="0.0" armature="0.0"/>
            <inertial pos="-0.014821 0.066451 -0.014793" mass="2.25401" fullinertia="0.010966 0.0044071 0.010782 0.001472 0.0002637 -0.001346"/>
            <geom name="yumi_link_2_l_capsule0" type="capsule" fromto="0 0 0 -0.03 0.17283 0.0" size="0.035" contype="4" conaffinity="2147483643"/>
            <body name="yumi_link_3_l" pos="-0.03 0.17283 0.0" quat="0.7071067811865476 -0.7071067811865475 0.0 0.0">
              <joint name="yumi_joint_7_l" type="hinge" axis="0.0 0.0 1.0" range="-2.94088 2.94088" damping="0.0" armature="0.0"/>
              <inertial pos="-0.019955 -0.019757 0.045189" mass="1.14796" fullinertia="0.002835 0.0030012 0.0020095 -0.0003387 0.0006559 0.0006265"/>
              <geom name="yumi_link_3_l_capsule0" type="capsule" fromto="0 0 0 -0.04188 0.0 0.07873" size="0.035" contype="4" conaffinity="2147483643"/>
              <body name="yumi_link_4_l" pos="-0.04188 0.0 0.07873" quat="0.5 0.5 -0.5 0.5">
                <joint name="yumi_joint_3_l" type="hinge" axis="0.0 0.0 1.0" range="-2.155482 1.396263" damping="0.0" armature="0.0"/>
                <inertial pos="0.019651 0.057018 -0.014196" mass="1.83034" fullinertia="0.0077469 0.0032992 0.0077278 -0.001442 -0.000311 -0.0009538"/>
                <geom name="yumi_link_4_l_capsule0" type="capsule" fromto="0 0 0 0.0405 0.16461 0.0" size="0.035" contype="4" conaffinity="2147483643"/>
                <body name="yumi_link_5_l" pos="0.0405 0.16461 0.0" quat="0.7071067811865476 -0.7071067811865475 0.0 0.0">
                  <joint name="yumi_joint_4_l" type="hinge" axis="0.0 0.0 1.0" range="-5.061455 5.061455" damping="0.0" armature="0.0"/>
                  <inertial pos="-0.009162 -0.019777 0.044485" mass="0.683703" fullinertia="0.0015627 0.0014564 0.00078267 -9.466e-5 0.0002486 0.0004375"/>
                  <geom name="yumi_link_5_l_capsule0" type="capsule" fromto="0 0 0 -0.027 0.0 0.10039" size="0.035" contype="4" conaffinity="2147483643"/>
                  <body name="yumi_link_6_l" pos="-0.027 0.0 0.10039" quat="0.7071067811865476 0.7071067811865475 0.0 0.0">
                    <joint name="yumi_joint_5_l" type="hinge" axis="0.0 0.0 1.0" range="-1.53589 2.408554" damping="0.0" armature="0.0"/>
                    <inertial pos="0.01249 -0.012345 -0.009804" mass="0.606118" fullinertia="0.00072921 0.00073022 0.00071946 -5.643e-6 -2.86e-5 2.485e-5"/>
                    <geom name="yumi_link_6_l_capsule0" type="capsule" fromto="0 0 0 0.027 0.029 0.0" size="0.035" contype="4" conaffinity="2147483643"/>
                    <body name="yumi_link_7_l" pos="0.027 0.029 0.0" quat="0.7071067811865476 -0.7071067811865475 0.0 0.0">
                      <joint name="yumi_joint_6_l" type="hinge" axis="0.0 0.0 1.0" range="-3.996804 3.996804" damping="0.0" armature="0.0"/>
                      <inertial pos="0.000195 0.000544 -0.006564" mass="0.0721865" fullinertia="2.0113e-5 1.9716e-5 2.3957e-5 6.69e-8 -5.66e-9 5.81e-7"/>
                      <body name="gripper_l_base" pos="0.0 0.0 0.007" quat="6.123233995736766e-17 0.0 0.0 1.0">
                        <inertial pos="0.0082 0.0117 0.052" mass="0.23" fullinertia="0.00021 0.00024 9e-5 0.0 0.0 0.0"/>
                        <geom name="gripper_l_base_capsule0" type="capsule" fromto="0 0 0 0.0 0.0 0.0837" size="0.035" contype="4" conaffinity="2147483643"/>
                        <body name="payload_l" pos="0.0 0.0 0.0837" quat="1.0 0.0 0.0 0.0">
                          <geom name="payload_l_visual0" type="box" size="0.03 0.03 0.03" pos="0.0 0.0 0.0" quat="1.0 0.0 0.0 0.0" rgba="0.85 0.55 0.2 1.0" group="1" contype="0" conaffinity="0"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <exclude body1="yumi_body" body2="yumi_link_1_r"/>
    <exclude body1="yumi_body" body2="yumi_link_1_l"/>
  </contact>
  <actuator>
    <motor name="yumi_joint_1_r_motor" joint="yumi_joint_1_r" gear="1" ctrlrange="-45.5 45.5" forcerange="-45.5 45.5"/>
    <motor name="yumi_joint_2_r_motor" joint="yumi_joint_2_r" gear="1" ctrlrange="-47.0 47.0" forcerange="-47.0 47.0"/>
    <motor name="yumi_joint_7_r_motor" joint="yumi_joint_7_r" gear="1" ctrlrange="-21.0 21.0" forcerange="-21.0 21.0"/>
    <motor name="yumi_joint_3_r_motor" joint="yumi_joint_3_r" gear="1" ctrlrange="-17.0 17.0" forcerange="-17.0 17.0"/>
    <motor name="yumi_joint_4_r_motor" joint="yumi_joint_4_r" gear="1" ctrlrange="-3.5 3.5" forcerange="-3.5 3.5"/>
    <motor name="yumi_joint_5_r_motor" joint="yumi_joint_5_r" gear="1" ctrlrange="-2.5 2.5" forcerange="-2.5 2.5"/>
    <motor name="yumi_joint_6_r_motor" joint="yumi_joint_6_r" gear="1" ctrlrange="-1.0 1.0" forcerange="-1.0 1.0"/>
    <motor name="yumi_joint_1_l_motor" joint="yumi_joint_1_l" gear="1" ctrlrange="-45.5 45.5" forcerange="-45.5 45.5"/>
    <motor name="yumi_joint_2_l_motor" joint="yumi_joint_2_l" gear="1" ctrlrange="-47.0 47.0" forcerange="-47.0 47.0"/>
    <motor name="yumi_joint_7_l_motor" joint="yumi_joint_7_l" gear="1" ctrlrange="-21.0 21.0" forcerange="-21.0 21.0"/>
    <motor name="yumi_joint_3_l_motor" joint="yumi_joint_3_l" gear="1" ctrlrange="-17.0 17.0" forcerange="-17.0 17.0"/>
    <motor name="yumi_joint_4_l_motor" joint="yumi_joint_4_l" gear="1" ctrlrange="-3.5 3.5" forcerange="-3.5 3.5"/>
    <motor name="yumi_joint_5_l_motor" joint="yumi_joint_5_l" gear="1" ctrlrange="-2.5 2.5" forcerange="-2.5 2.5"/>
    <motor name="yumi_joint_6_l_motor" joint="yumi_joint_6_l" gear="1" ctrlrange="-1.0 1.0" forcerange="-1.0 1.0"/>
  </actuator>
  <keyframe><key name="home" qpos="0.0 -2.2689280275926285 -2.356194490192345 0.5235987755982988 0.0 0.6981317007977318 0.0 -0.0 -2.2689280275926285 2.356194490192345 0.5235987755982988 -0.0 0.6981317007977318 -0.0"/></keyframe>
</mujoco>

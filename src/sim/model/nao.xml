<!--
  naowalk simulated Nao H25 V6 (MuJoCo 2.2 schema). Written for this project from published numbers only;
  every number is from the model fact sheet src/sim/model/README.md (beside this file; section in
  brackets), which names the public source of each.

  Frames: each body frame is the frame of the joint that moves it (URDF link frame; all joint frames
  have the torso orientation at the zero pose [0]). Names: bodies = URDF link names, joints = LoLA
  joint names (plus RHipYawPitch, the second half of the shared hip motor), actuators = LoLA joint
  names in LoLA order (actuator i drives LoLA index i) (src/module/README.md, "Joint order").
  Link offsets [1.1], axes [1.2], V6 ranges [1.3] (RKneePitch: V6 value), masses / CoM / inertia about
  the CoM [2.1] (URDF5; `fullinertia` = ixx iyy izz ixy ixz iyz, about the CoM as MuJoCo expects),
  V6 head mass and CoM [2.2] with the V5 head tensor scaled by the mass ratio 0.65973/0.60533.

  Soles [3.1]: boxes with the real extent around the ankle: toe +0.100, heel -0.050, outer edge
  0.050, inner edge 0.039, bottom 45.19 mm below AnkleRoll [1.1 FootHeight], so the tipping edge is
  the real one. Sites `l_sole` / `r_sole` are the sole frames (NAOqi LLeg/RLeg effector) for FK tests.
  FSR sites [3.2] mark the sensor positions; their readings are computed in code from the sole
  contact forces (box-plane contacts exist only at the box corners).

  Servo gains, damping, armature, friction loss and torque limits are NOT here: they are set at load
  time from SimParameters (src/sim/sim_parameters.ini), so that file is the single source of them.
  Actuators are plain torque motors; the position servo runs in code (stiffness scales its torque).

  Collision filter: robot geoms contype=2 conaffinity=1, floor contype=1 conaffinity=2, so the robot
  collides with the floor only; soles additionally carry bit 4 in both masks so the feet cannot pass
  through each other.
-->
<mujoco model="nao_v6">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81" cone="pyramidal"/>
  <size nconmax="100" njmax="400"/>

  <!-- Rendering only (naowalk-sim --video/--frames, src/sim/render): nothing here enters the physics. The
       offscreen buffer is the video's frame size; the checker floor (0.25 m squares) shows the robot moving
       relative to the ground; a fixed directional light without shadows (shadows double llvmpipe's cost). -->
  <visual>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="floor_checker" type="2d" builtin="checker" width="64" height="64"
             rgb1="0.22 0.27 0.33" rgb2="0.32 0.37 0.43"/>
    <material name="floor_checker" texture="floor_checker" texrepeat="2 2" texuniform="true" reflectance="0"/>
  </asset>

  <default>
    <joint limited="true" damping="0" armature="0" frictionloss="0"/>
    <geom contype="2" conaffinity="1" condim="3" friction="1 0.005 0.0001" rgba="0.8 0.8 0.85 1"/>
    <motor ctrllimited="false" gear="1"/>
    <site size="0.004" rgba="1 0 0 1"/>
  </default>

  <worldbody>
    <geom name="floor" type="plane" size="0 0 1" contype="1" conaffinity="2" material="floor_checker"/>
    <light name="sun" directional="true" pos="0 0 3" dir="0.3 0.4 -1" diffuse="0.5 0.5 0.5" castshadow="false"/>

    <body name="torso" pos="0 0 0.32">
      <freejoint name="root"/>
      <inertial pos="-0.00413 0 0.04342" mass="1.04956"
                fullinertia="3.0836e-03 2.8835e-03 1.5924e-03 1.431e-05 -3.302e-05 -2.708e-05"/>
      <geom name="torso_box" type="box" pos="-0.01 0 0.04" size="0.045 0.07 0.075"/>
      <site name="imu_accel" pos="-0.008 0.00606 0.027"/>
      <site name="imu_gyro" pos="-0.008 0.006 0.029"/>

      <!-- head -->
      <body name="Neck" pos="0 0 0.1265">
        <joint name="HeadYaw" type="hinge" axis="0 0 1" range="-2.08567 2.08567"/>
        <inertial pos="-1e-05 0 -0.02742" mass="0.07842"
                  fullinertia="1.6032e-05 1.7039e-05 5.5337e-06 1.570e-09 3.163e-09 -5.295e-08"/>
        <body name="Head" pos="0 0 0">
          <joint name="HeadPitch" type="hinge" axis="0 1 0" range="-0.671952 0.514872"/>
          <inertial pos="0.00109 0.00146 0.05719" mass="0.65973"
                    fullinertia="1.04385e-03 8.9025e-04 1.07350e-03 9.578e-06 5.817e-06 -3.265e-05"/>
          <geom name="head_sphere" type="sphere" pos="0 0 0.058" size="0.068"/>
        </body>
      </body>

      <!-- left arm -->
      <body name="LShoulder" pos="0 0.098 0.100">
        <joint name="LShoulderPitch" type="hinge" axis="0 1 0" range="-2.08567 2.08567"/>
        <inertial pos="-0.00165 -0.02663 0.00014" mass="0.09304"
                  fullinertia="1.8302e-05 1.3901e-05 2.0186e-05 2.060e-06 1.888e-09 -3.666e-07"/>
        <body name="LBicep" pos="0 0 0">
          <joint name="LShoulderRoll" type="hinge" axis="0 0 1" range="-0.314159 1.32645"/>
          <inertial pos="0.02455 0.00563 0.0033" mass="0.15777"
                    fullinertia="8.7181e-05 2.7471e-04 2.4181e-04 -2.534e-05 -1.421e-05 4.714e-07"/>
          <geom name="l_upperarm" type="capsule" fromto="0.015 0 0 0.09 0 0" size="0.028"/>
          <body name="LElbow" pos="0.105 0.015 0">
            <joint name="LElbowYaw" type="hinge" axis="1 0 0" range="-2.08567 2.08567"/>
            <inertial pos="-0.02744 0 -0.00014" mass="0.06483"
                      fullinertia="5.5959e-06 2.6618e-05 2.7629e-05 4.210e-09 2.922e-07 -1.840e-09"/>
            <body name="LForeArm" pos="0 0 0">
              <joint name="LElbowRoll" type="hinge" axis="0 0 1" range="-1.54462 -0.0349066"/>
              <inertial pos="0.02556 0.00281 0.00076" mass="0.07761"
                        fullinertia="2.4675e-05 3.8384e-05 3.5971e-05 3.232e-06 1.582e-06 1.392e-07"/>
              <geom name="l_forearm" type="capsule" fromto="0 0 0 0.05 0 0" size="0.024"/>
              <body name="l_wrist" pos="0.05595 0 0">
                <joint name="LWristYaw" type="hinge" axis="1 0 0" range="-1.82387 1.82387"/>
                <!-- hand mass minus the 0.5 g finger dummy below -->
                <inertial pos="0.03434 -0.00088 0.00308" mass="0.18483"
                          fullinertia="6.8648e-05 1.3576e-04 1.3323e-04 1.155e-07 -2.873e-06 2.675e-06"/>
                <geom name="l_hand" type="capsule" fromto="0 0 0 0.06 0 -0.005" size="0.022"/>
                <site name="l_hand_effector" pos="0.05775 0 -0.01231"/>
                <!-- LHand (0 closed .. 1 open) needs a joint: a tiny finger body at the hand CoM -->
                <body name="l_gripper" pos="0.03434 -0.00088 0.00308">
                  <joint name="LHand" type="hinge" axis="1 0 0" range="0 1"/>
                  <inertial pos="0 0 0" mass="0.0005" diaginertia="1e-7 1e-7 1e-7"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- right arm (y mirrored) -->
      <body name="RShoulder" pos="0 -0.098 0.100">
        <joint name="RShoulderPitch" type="hinge" axis="0 1 0" range="-2.08567 2.08567"/>
        <inertial pos="-0.00165 0.02663 0.00014" mass="0.09304"
                  fullinertia="1.8302e-05 1.3901e-05 2.0186e-05 -2.060e-06 1.888e-09 3.666e-07"/>
        <body name="RBicep" pos="0 0 0">
          <joint name="RShoulderRoll" type="hinge" axis="0 0 1" range="-1.32645 0.314159"/>
          <inertial pos="0.02455 -0.00563 0.0033" mass="0.15777"
                    fullinertia="1.0340e-04 2.7077e-04 2.5453e-04 5.488e-05 -1.326e-05 9.167e-06"/>
          <geom name="r_upperarm" type="capsule" fromto="0.015 0 0 0.09 0 0" size="0.028"/>
          <body name="RElbow" pos="0.105 -0.015 0">
            <joint name="RElbowYaw" type="hinge" axis="1 0 0" range="-2.08567 2.08567"/>
            <inertial pos="-0.02744 0 -0.00014" mass="0.06483"
                      fullinertia="5.5959e-06 2.6618e-05 2.7629e-05 4.210e-09 2.922e-07 -1.840e-09"/>
            <body name="RForeArm" pos="0 0 0">
              <joint name="RElbowRoll" type="hinge" axis="0 0 1" range="0.0349066 1.54462"/>
              <inertial pos="0.02556 -0.00281 0.00076" mass="0.07761"
                        fullinertia="2.4733e-05 3.8472e-05 3.5932e-05 -3.242e-06 9.065e-07 -1.388e-07"/>
              <geom name="r_forearm" type="capsule" fromto="0 0 0 0.05 0 0" size="0.024"/>
              <body name="r_wrist" pos="0.05595 0 0">
                <joint name="RWristYaw" type="hinge" axis="1 0 0" range="-1.82387 1.82387"/>
                <inertial pos="0.03434 0.00088 0.00308" mass="0.18483"
                          fullinertia="6.8648e-05 1.3576e-04 1.3323e-04 1.132e-05 -2.873e-06 3.680e-06"/>
                <geom name="r_hand" type="capsule" fromto="0 0 0 0.06 0 -0.005" size="0.022"/>
                <site name="r_hand_effector" pos="0.05775 0 -0.01231"/>
                <body name="r_gripper" pos="0.03434 0.00088 0.00308">
                  <joint name="RHand" type="hinge" axis="1 0 0" range="0 1"/>
                  <inertial pos="0 0 0" mass="0.0005" diaginertia="1e-7 1e-7 1e-7"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- left leg -->
      <body name="LPelvis" pos="0 0.05 -0.085">
        <joint name="LHipYawPitch" type="hinge" axis="0 0.707106 -0.707106" range="-1.14529 0.740718"/>
        <inertial pos="-0.00781 -0.01114 0.02661" mass="0.06981"
                  fullinertia="2.3407e-05 4.7636e-05 4.9702e-05 1.079e-06 -1.760e-06 2.761e-06"/>
        <body name="LHip" pos="0 0 0">
          <joint name="LHipRoll" type="hinge" axis="1 0 0" range="-0.379435 0.79046"/>
          <inertial pos="-0.01549 0.00029 -0.00515" mass="0.14053"
                    fullinertia="2.3844e-05 6.0825e-05 5.4369e-05 -6.536e-07 7.129e-06 -2.141e-07"/>
          <body name="LThigh" pos="0 0 0">
            <joint name="LHipPitch" type="hinge" axis="0 1 0" range="-1.53589 0.48398"/>
            <inertial pos="0.00138 0.00221 -0.05373" mass="0.38968"
                      fullinertia="5.0984e-04 4.6536e-04 3.0110e-04 2.113e-06 5.641e-05 -7.910e-06"/>
            <geom name="l_thigh" type="capsule" fromto="0 0 -0.01 0 0 -0.085" size="0.035"/>
            <body name="LTibia" pos="0 0 -0.100">
              <joint name="LKneePitch" type="hinge" axis="0 1 0" range="-0.0923279 2.11255"/>
              <inertial pos="0.00453 0.00225 -0.04936" mass="0.30142"
                        fullinertia="4.4617e-04 3.8808e-04 1.8552e-04 3.706e-06 -3.090e-05 6.020e-06"/>
              <geom name="l_shin" type="capsule" fromto="0 0 -0.01 0 0 -0.085" size="0.03"/>
              <body name="LAnklePitch" pos="0 0 -0.1029">
                <joint name="LAnklePitch" type="hinge" axis="0 1 0" range="-1.18944 0.922581"/>
                <inertial pos="0.00045 0.00029 0.00685" mass="0.13416"
                          fullinertia="3.2203e-05 6.7943e-05 5.4827e-05 -8.832e-09 4.275e-06 2.848e-07"/>
                <body name="l_ankle" pos="0 0 0">
                  <joint name="LAnkleRoll" type="hinge" axis="1 0 0" range="-0.397761 0.768992"/>
                  <inertial pos="0.02542 0.0033 -0.03239" mass="0.17184"
                            fullinertia="8.7291e-05 3.5302e-04 4.1285e-04 8.719e-06 -2.106e-06 3.735e-07"/>
                  <!-- x -0.050..+0.100, y -0.039 (inner)..+0.050 (outer), bottom z -0.04519 -->
                  <geom name="l_sole_box" type="box" pos="0.025 0.0055 -0.03769" size="0.075 0.0445 0.0075"
                        contype="6" conaffinity="5"/>
                  <site name="l_sole" pos="0 0 -0.04519"/>
                  <site name="l_fsr_fl" pos="0.07025 0.0299 -0.04519"/>
                  <site name="l_fsr_fr" pos="0.07025 -0.0231 -0.04519"/>
                  <site name="l_fsr_rl" pos="-0.03025 0.0299 -0.04519"/>
                  <site name="l_fsr_rr" pos="-0.02965 -0.0191 -0.04519"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- right leg (y mirrored; HipYawPitch axis mirrored so one angle moves both legs symmetrically) -->
      <body name="RPelvis" pos="0 -0.05 -0.085">
        <joint name="RHipYawPitch" type="hinge" axis="0 0.707106 0.707106" range="-1.14529 0.740718"/>
        <inertial pos="-0.00781 0.01114 0.02661" mass="0.06981"
                  fullinertia="3.1877e-05 5.1836e-05 5.3966e-05 -1.072e-06 -1.773e-06 -7.007e-06"/>
        <body name="RHip" pos="0 0 0">
          <joint name="RHipRoll" type="hinge" axis="1 0 0" range="-0.79046 0.379435"/>
          <inertial pos="-0.01549 -0.00029 -0.00515" mass="0.14053"
                    fullinertia="2.3848e-05 6.0824e-05 5.4373e-05 6.121e-07 7.102e-06 2.124e-07"/>
          <body name="RThigh" pos="0 0 0">
            <joint name="RHipPitch" type="hinge" axis="0 1 0" range="-1.53589 0.48398"/>
            <inertial pos="0.00138 -0.00221 -0.05373" mass="0.38968"
                      fullinertia="5.1061e-04 4.6650e-04 3.0133e-04 -2.028e-06 5.699e-05 7.096e-06"/>
            <geom name="r_thigh" type="capsule" fromto="0 0 -0.01 0 0 -0.085" size="0.035"/>
            <body name="RTibia" pos="0 0 -0.100">
              <joint name="RKneePitch" type="hinge" axis="0 1 0" range="-0.103083 2.120198"/>
              <inertial pos="0.00453 -0.00225 -0.04936" mass="0.30142"
                        fullinertia="4.4692e-04 3.8771e-04 1.8374e-04 -3.969e-06 -3.940e-05 -5.000e-06"/>
              <geom name="r_shin" type="capsule" fromto="0 0 -0.01 0 0 -0.085" size="0.03"/>
              <body name="RAnklePitch" pos="0 0 -0.1029">
                <joint name="RAnklePitch" type="hinge" axis="0 1 0" range="-1.1863 0.932006"/>
                <inertial pos="0.00045 -0.00029 0.00685" mass="0.13416"
                          fullinertia="3.2202e-05 6.7988e-05 5.4875e-05 4.683e-08 4.288e-06 -2.711e-07"/>
                <body name="r_ankle" pos="0 0 0">
                  <joint name="RAnkleRoll" type="hinge" axis="1 0 0" range="-0.768992 0.397761"/>
                  <inertial pos="0.02542 -0.0033 -0.03239" mass="0.17184"
                            fullinertia="8.7151e-05 3.5216e-04 4.1213e-04 -8.540e-06 -2.352e-06 -4.817e-07"/>
                  <!-- x -0.050..+0.100, y -0.050 (outer)..+0.039 (inner), bottom z -0.04519 -->
                  <geom name="r_sole_box" type="box" pos="0.025 -0.0055 -0.03769" size="0.075 0.0445 0.0075"
                        contype="6" conaffinity="5"/>
                  <site name="r_sole" pos="0 0 -0.04519"/>
                  <site name="r_fsr_fl" pos="0.07025 0.0231 -0.04519"/>
                  <site name="r_fsr_fr" pos="0.07025 -0.0299 -0.04519"/>
                  <site name="r_fsr_rl" pos="-0.03025 0.0191 -0.04519"/>
                  <site name="r_fsr_rr" pos="-0.02965 -0.0299 -0.04519"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <!-- one physical motor drives both HipYawPitch joints [1.2]: qR = qL -->
    <joint name="hip_yaw_pitch_coupling" joint1="RHipYawPitch" joint2="LHipYawPitch" polycoef="0 1 0 0 0"/>
  </equality>

  <!-- The shared hip motor drives both joints: its torque is split over the two joints through a
       fixed tendon (length = mean angle), so the equality only carries the left/right asymmetry. -->
  <tendon>
    <fixed name="hip_yaw_pitch_motor">
      <joint joint="LHipYawPitch" coef="0.5"/>
      <joint joint="RHipYawPitch" coef="0.5"/>
    </fixed>
  </tendon>

  <!-- torque motors in LoLA order: actuator i = LoLA index i; LHipYawPitch is the shared motor -->
  <actuator>
    <motor name="HeadYaw" joint="HeadYaw"/>
    <motor name="HeadPitch" joint="HeadPitch"/>
    <motor name="LShoulderPitch" joint="LShoulderPitch"/>
    <motor name="LShoulderRoll" joint="LShoulderRoll"/>
    <motor name="LElbowYaw" joint="LElbowYaw"/>
    <motor name="LElbowRoll" joint="LElbowRoll"/>
    <motor name="LWristYaw" joint="LWristYaw"/>
    <motor name="LHipYawPitch" tendon="hip_yaw_pitch_motor"/>
    <motor name="LHipRoll" joint="LHipRoll"/>
    <motor name="LHipPitch" joint="LHipPitch"/>
    <motor name="LKneePitch" joint="LKneePitch"/>
    <motor name="LAnklePitch" joint="LAnklePitch"/>
    <motor name="LAnkleRoll" joint="LAnkleRoll"/>
    <motor name="RHipRoll" joint="RHipRoll"/>
    <motor name="RHipPitch" joint="RHipPitch"/>
    <motor name="RKneePitch" joint="RKneePitch"/>
    <motor name="RAnklePitch" joint="RAnklePitch"/>
    <motor name="RAnkleRoll" joint="RAnkleRoll"/>
    <motor name="RShoulderPitch" joint="RShoulderPitch"/>
    <motor name="RShoulderRoll" joint="RShoulderRoll"/>
    <motor name="RElbowYaw" joint="RElbowYaw"/>
    <motor name="RElbowRoll" joint="RElbowRoll"/>
    <motor name="RWristYaw" joint="RWristYaw"/>
    <motor name="LHand" joint="LHand"/>
    <motor name="RHand" joint="RHand"/>
  </actuator>

  <sensor>
    <gyro name="gyro" site="imu_gyro"/>
    <accelerometer name="accelerometer" site="imu_accel"/>
  </sensor>
</mujoco>

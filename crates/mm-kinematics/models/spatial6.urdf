<?xml version="1.0"?>
<!-- The thesis' spatial 6-DoF mobile manipulator (section 3.2, Fig. 3.6-3.7): the first
     three joints of a UR10 on a Clearpath Ridgeback omnidirectional base, written as a URDF
     tree; the same robot as mm_kinematics::spatial::SpatialModel::default().

     Coordinates: the tree is base-first, q_tree = [x_b, y_b, theta, q1, q2, q3]; the
     closed-form model uses the thesis order q = [q1, q2, q3, x_b, y_b, theta]. Joints:
     base_x_joint, base_y_joint (prismatic along x and y of the world), base_theta_joint
     (continuous yaw), shoulder_pan_joint (q1, about z), shoulder_lift_joint (q2) and
     elbow_joint (q3), both about -y of their frames so that positive angles lift the arm
     (q2 = elevation of the upper arm above the horizontal, q3 = forearm relative to the
     upper arm). At q = 0 the arm is stretched horizontally forward along the base heading.
     Relation to the UR10's own angles: q1 = shoulder_pan, q2 = -shoulder_lift,
     q3 = -elbow. The wrist joints are fixed (as in the thesis); the end-effector ee_link
     (the unique leaf) is the wrist centre at the end of the forearm, x along the forearm.
     Gravity (0, 0, -9.81).

     Geometry (ROBOT.md): arm mount at (0.27, 0, 0.653) m in the base frame (the 0.01 m
     lateral mount offset and the UR10's lateral shoulder/elbow offsets are ignored, as in
     the thesis); shoulder 0.1273 m above the mount (l1 = 0.7803 m above the ground);
     upper arm l2 = 0.612 m; forearm l3 = 0.5723 m.
     Inertials (documented defaults): base 135 kg (published spec), a uniform
     0.96 x 0.793 x 0.316 m box with its centre 0.158 m above the ground; the published UR10
     link inertials (base, shoulder, upper arm, forearm), rotated into these link frames
     (the long axis of each arm link is its x axis here, z in the UR10's own URDF); the three
     wrist links (1.96 + 1.96 + 0.202 kg) lumped at the wrist centre with the sum of their
     principal inertias (their offsets ignored).
     Limits: UR10 speed 2.16, 2.16, 3.15 rad/s, torque 330, 330, 150 N m, positions +-2 pi
     (elbow +-pi); Ridgeback 1.1 m/s, 1.1 m/s, 2.0 rad/s. -->
<robot name="spatial6">
  <link name="world"/>
  <joint name="base_x_joint" type="prismatic">
    <parent link="world"/>
    <child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1000" upper="1000" effort="1000" velocity="1.1"/>
  </joint>
  <link name="base_x_link"/>
  <joint name="base_y_joint" type="prismatic">
    <parent link="base_x_link"/>
    <child link="base_y_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1000" upper="1000" effort="1000" velocity="1.1"/>
  </joint>
  <link name="base_y_link"/>
  <joint name="base_theta_joint" type="continuous">
    <parent link="base_y_link"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="500" velocity="2.0"/>
  </joint>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.158" rpy="0 0 0"/>
      <mass value="135.0"/>
      <inertia ixx="8.197931" ixy="0" ixz="0" iyy="11.491380" iyz="0" izz="17.442551"/>
    </inertial>
  </link>
  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="arm_base_link"/>
    <origin xyz="0.27 0 0.653" rpy="0 0 0"/>
  </joint>
  <link name="arm_base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0061063" ixy="0" ixz="0" iyy="0.0061063" iyz="0" izz="0.01125"/>
    </inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="arm_base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1273" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330" velocity="2.16"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="7.778"/>
      <inertia ixx="0.0314743" ixy="0" ixz="0" iyy="0.0314743" iyz="0" izz="0.0218756"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330" velocity="2.16"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0.306 0 0" rpy="0 0 0"/>
      <mass value="12.93"/>
      <inertia ixx="0.0363656" ixy="0" ixz="0" iyy="0.4217538" iyz="0" izz="0.4217538"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.612 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.15"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="0.28615 0 0" rpy="0 0 0"/>
      <mass value="3.87"/>
      <inertia ixx="0.0108844" ixy="0" ixz="0" iyy="0.1110697" iyz="0" izz="0.1110697"/>
    </inertial>
  </link>
  <joint name="wrist_fixed_joint" type="fixed">
    <parent link="forearm_link"/>
    <child link="ee_link"/>
    <origin xyz="0.5723 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ee_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.122"/>
      <inertia ixx="0.0107429" ixy="0" ixz="0" iyy="0.0107429" iyz="0" izz="0.0115931"/>
    </inertial>
  </link>
</robot>

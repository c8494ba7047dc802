<?xml version="1.0"?>
<!-- The thesis' planar 3-DoF mobile manipulator (section 3.1, Fig. 3.2), written as a URDF
     tree; the same robot as mm_kinematics::planar::PlanarModel::default() with the masses of
     mm_kinematics::planar::PlanarInertials::default().

     Coordinates: the tree is base-first, q_tree = [x_b, q1, q2]; the closed-form model uses
     the thesis order q = [q1, q2, x_b] (Eq. 3.11). Joints: base_x_joint (prismatic along x),
     shoulder_joint and elbow_joint (revolute about z). The robot moves in the vertical x-y
     plane of the world (y up): use gravity (0, -9.81, 0) for its dynamics, not the URDF
     default (0, 0, -9.81). End-effector: ee_link (the unique leaf), the tip of link 2, its
     x axis along link 2.

     Geometry: l1 = l2 = 3.5 m (reach 7, thesis Listing 5.1), arm base at d = 0, h = 0.
     Inertials (the thesis gives none; documented defaults):
       base_link: m0 = 10 kg, a point mass (the base only translates, so no rotational
         inertia of it ever enters the dynamics);
       link1, link2: m = 5 kg uniform rods, COM at l/2 = 1.75 m along the link,
         I = m l^2 / 12 = 5.104166666666667 kg m^2 about z through the COM. Only izz enters
         the planar dynamics; ixx and iyy are set equal to it so that the tensor is a valid
         (positive definite) rigid-body inertia.
     Limits: the thesis states none. The revolute limits (+-2 pi) and the base range
     (+-1000 m) only make the file conform to the URDF specification; effort and velocity
     are unbounded in the thesis and are left out. -->
<robot name="planar3">
  <link name="world"/>
  <joint name="base_x_joint" type="prismatic">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1000" upper="1000" effort="1000" velocity="10"/>
  </joint>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="shoulder_joint" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="1000" velocity="10"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="1.75 0 0" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="5.104166666666667" ixy="0" ixz="0" iyy="5.104166666666667" iyz="0" izz="5.104166666666667"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="3.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="1000" velocity="10"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="1.75 0 0" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="5.104166666666667" ixy="0" ixz="0" iyy="5.104166666666667" iyz="0" izz="5.104166666666667"/>
    </inertial>
  </link>
  <joint name="ee_joint" type="fixed">
    <parent link="link2"/>
    <child link="ee_link"/>
    <origin xyz="3.5 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ee_link"/>
</robot>

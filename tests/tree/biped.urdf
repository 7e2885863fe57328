<robot name="biped">
  <link name="base"><inertial><origin xyz="0 0 0.1"/><mass value="2.0"/>
    <inertia ixx="0.1" iyy="0.12" izz="0.08" ixy="0.001" ixz="0" iyz="0"/></inertial></link>
  <joint name="hip_l" type="continuous"><parent link="base"/><child link="thigh_l"/>
    <origin xyz="0 0.1 0" rpy="0.2 0 1.5707963267948966"/><axis xyz="0 1 0"/></joint>
  <link name="thigh_l"><inertial><origin xyz="0 0.01 -0.2"/><mass value="1.0"/>
    <inertia ixx="0.01" iyy="0.012" izz="0.002" ixy="0" ixz="0.0005" iyz="0"/></inertial></link>
  <joint name="knee_l" type="prismatic"><parent link="thigh_l"/><child link="shin_l"/>
    <origin xyz="0 0 -0.4"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
  <link name="shin_l"><inertial><origin xyz="0 0 -0.2"/><mass value="0.5"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="foot_l_fix" type="fixed"><parent link="shin_l"/><child link="foot_l"/><origin xyz="0 0 -0.3"/></joint>
  <link name="foot_l"/>
  <joint name="hip_r" type="continuous"><parent link="base"/><child link="leg_r"/>
    <origin xyz="0 -0.1 0"/><axis xyz="0.6 0 0.8"/></joint>
  <link name="leg_r"><inertial><origin xyz="0.02 0 -0.2"/><mass value="1.0"/>
    <inertia ixx="0.01" iyy="0.011" izz="0.002" ixy="0" ixz="0" iyz="0.0003"/></inertial></link>
  <joint name="foot_r_fix" type="fixed"><parent link="leg_r"/><child link="foot_r"/><origin xyz="0 0 -0.5" rpy="0 0.3 0"/></joint>
  <link name="foot_r"/>
</robot>

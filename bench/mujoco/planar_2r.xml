<!-- The lecture's planar 2R arm (models/planar_2r.toml) for MuJoCo: two hinges about z,
     point masses m1 = 2 kg at the tip of link 1 (a1 = 0.5 m) and m2 = 1 kg at the tip of
     link 2 (a2 = 0.4 m), gravity 9.81 along -y, no friction (robot-sim's side runs with
     b1 = b2 = c1 = c2 = 0). q = 0 is the arm stretched along +x, as in the DH table.
     MuJoCo refuses a moving body without rotational inertia ("mass and inertia of moving
     bodies must be larger than mjMINVAL"): each point mass gets 1e-14 kg m^2 about each
     axis, which moves q at 1 s by 3.4e-13 rad (the whole difference to robot-sim's). -->
<mujoco model="planar_2r">
  <compiler angle="radian" inertiafromgeom="false" balanceinertia="false" boundmass="0" boundinertia="0"/>
  <option gravity="0 -9.81 0" integrator="RK4" timestep="0.001"/>
  <worldbody>
    <body name="link1" pos="0 0 0">
      <joint name="q1" type="hinge" axis="0 0 1" pos="0 0 0"/>
      <inertial pos="0.5 0 0" mass="2" diaginertia="1e-14 1e-14 1e-14"/>
      <body name="link2" pos="0.5 0 0">
        <joint name="q2" type="hinge" axis="0 0 1" pos="0 0 0"/>
        <inertial pos="0.4 0 0" mass="1" diaginertia="1e-14 1e-14 1e-14"/>
      </body>
    </body>
  </worldbody>
</mujoco>

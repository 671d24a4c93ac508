<!-- A differential-drive robot for cbfkit.physics (chapter 11), SI units (m, kg, s, rad).

     The body frame "robot" has its origin at the axle midpoint (X, Y), at wheel-axle height,
     x forward: the state (X, Y, theta) of the unicycle of paper A (eq. 1). Every geom of the
     robot lies inside the vertical cylinder of radius r = 0.2 m about that point (the chassis
     is that cylinder), so the robot's footprint is the body disc of cbfkit.scenes.RobotParams.

     Two driven wheels (radius 0.06 m, track 0.30 m) on hinges, each with a velocity servo
     (torque = kv (omega_cmd - omega), kv 2 N m s/rad) saturated at 2 N m; a frictionless
     ball caster at the rear. cbfkit.physics.model adds per scene: the floor (a plane, or a height
     field of bumps), its friction, gravity tilted for a slope, the payload's mass and position,
     and the obstacles as fixed cylinders in the world body (a collision is a MuJoCo contact). -->
<mujoco model="cbfkit-diffdrive">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" gravity="0 0 -9.81"/>
  <default>
    <geom contype="1" conaffinity="1" friction="0.1 0.005 0.0001" solref="0.01 1"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.1" friction="0.8 0.005 0.0001"/>
    <body name="robot" pos="0 0 0.06">
      <freejoint name="root"/>
      <geom name="chassis" type="cylinder" size="0.2 0.035" pos="0 0 0.045" mass="4.0" rgba="0.2 0.4 0.8 1"/>
      <geom name="caster" type="sphere" size="0.03" pos="-0.14 0 -0.03" mass="0.05" priority="1" condim="1"
            friction="0 0 0"/>
      <body name="payload" pos="0 0 0.11">
        <geom name="payload" type="box" size="0.08 0.08 0.03" mass="0.01" rgba="0.8 0.6 0.2 1"/>
      </body>
      <body name="wheel_left" pos="0 0.15 0">
        <joint name="left" type="hinge" axis="0 1 0" damping="0.002"/>
        <geom name="wheel_left" type="cylinder" size="0.06 0.015" zaxis="0 1 0" mass="0.3" rgba="0.1 0.1 0.1 1"/>
      </body>
      <body name="wheel_right" pos="0 -0.15 0">
        <joint name="right" type="hinge" axis="0 1 0" damping="0.002"/>
        <geom name="wheel_right" type="cylinder" size="0.06 0.015" zaxis="0 1 0" mass="0.3" rgba="0.1 0.1 0.1 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <velocity name="left" joint="left" kv="2.0" ctrlrange="-25 25" forcerange="-2.0 2.0"/>
    <velocity name="right" joint="right" kv="2.0" ctrlrange="-25 25" forcerange="-2.0 2.0"/>
  </actuator>
</mujoco>

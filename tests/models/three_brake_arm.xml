<mujoco model="three_brake_arm">
  <compiler angle="radian"/>
  <option timestep="0.00025" integrator="implicitfast" noslip_iterations="10"/>
  <default>
    <default class="link">
      <joint type="hinge" axis="0 0 1"/>
      <geom type="capsule" size="0.008" contype="0" conaffinity="0"/>
    </default>
    <default class="brake">
      <tendon frictionloss="0" armature="1e-5"/>
    </default>
  </default>
  <worldbody>
    <body name="shoulder" pos="-0.112 0 0">
      <joint name="j1" class="link"/>
      <geom name="upper_arm" class="link" fromto="0 0 0 0.23 0 0" mass="0.25"/>
      <body name="forearm" pos="0.23 0 0">
        <joint name="j2" class="link" ref="-1.5"/>
        <geom name="lower_arm" class="link" fromto="0 0 0 0.16 0 0" mass="0.15"/>
        <body name="tool" pos="0.16 0 0">
          <geom name="knob" type="sphere" size="0.012" mass="0.1" contype="0" conaffinity="0"/>
          <site name="handle"/>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="brake1" class="brake"><joint joint="j1" coef="4"/></fixed>
    <fixed name="brake2" class="brake"><joint joint="j1" coef="4"/><joint joint="j2" coef="4"/></fixed>
    <fixed name="brake3" class="brake"><joint joint="j2" coef="4"/></fixed>
  </tendon>
</mujoco>

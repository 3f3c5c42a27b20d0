<mujoco model="coupled_tendon_arm">
  <!-- Planar 2R arm, hinge axes along z, with a coupled tendon drive to two base-mounted
       brakes. Brake shaft angles are theta_B = C q with C = [[k1, 0], [k2, k2]]: each brake
       shaft is a fixed tendon whose joint coefficients are one row of C. Brake torque is the
       tendon's frictionloss, set by the simulator every physics step. -->
  <compiler angle="radian"/>

  <default>
    <default class="arm">
      <joint type="hinge" axis="0 0 1" damping="0" limited="false"/>
      <geom type="capsule" size="0.008" contype="0" conaffinity="0" rgba="0.55 0.6 0.68 1"/>
      <default class="handle">
        <geom type="sphere" size="0.012" rgba="0.9 0.45 0.1 1"/>
      </default>
    </default>
    <default class="brake">
      <!-- armature: brake rotor inertia, kg m^2 on the brake shaft (reflected to the joints
           as C^T diag(armature) C). frictionloss is overwritten every physics step. -->
      <tendon frictionloss="0" armature="1e-5"/>
    </default>
  </default>

  <worldbody>
    <body name="base" pos="-0.112 0 0">
      <body name="link1">
        <joint name="j1" class="arm"/>
        <geom name="link1_geom" class="arm" fromto="0 0 0 0.23 0 0" mass="0.25"/>
        <body name="link2" pos="0.23 0 0">
          <joint name="j2" class="arm"/>
          <geom name="link2_geom" class="arm" fromto="0 0 0 0.16 0 0" mass="0.15"/>
          <body name="handle" pos="0.16 0 0">
            <geom name="handle_geom" class="handle" mass="0.1"/>
            <site name="handle" pos="0 0 0" size="0.005"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="brake1" class="brake">
      <joint joint="j1" coef="4"/>
    </fixed>
    <fixed name="brake2" class="brake">
      <joint joint="j1" coef="4"/>
      <joint joint="j2" coef="4"/>
    </fixed>
  </tendon>
</mujoco>

<mujoco model="five_bar_pter_scene">
  <!-- Five-bar with four brakes in P-TER's arrangement (Book et al.): brake1 links proximal1 to
       the base, brake2 proximal2 to the base, brake3 couples them directly (resists j1 - j2),
       brake4 inversely (resists j1 + j2). theta_B = C q with
       C = k [[1, 0], [0, 1], [1, -1], [1, 1]], k = 4 on every brake. -->
  <option timestep="0.000125" integrator="implicitfast" noslip_iterations="10" gravity="0 0 -9.81">
    <!-- island: off. The loop closure couples every dof, so the chain is one constraint
         island and island discovery only costs time (tests/test_solver_shortcuts.py). -->
    <flag island="disable"/>
  </option>
  <include file="five_bar.xml"/>

  <default>
    <default class="brake">
      <!-- solimpfriction: the brake's impedance in MuJoCo's main solve. With the default
           (0.9, 0.95) the main solve lets a stuck brake creep and the noslip pass then cancels
           the creep by changing the friction force alone, leaving the loop closure (solved
           before) a force mismatch that opens the loop by 1.7 um under a 3 N push; 0.9999
           makes the main solve's friction nearly hard: 4 nm (README, creep).
           solreffriction: the friction row tracks a reference deceleration -b v with
           b = 2 / timeconst; when the hand decelerates the shaft faster than that, MuJoCo's
           friction pushes along the motion (an active brake: 0.05 W measured with the default
           0.02 s). 2 x timestep / 0.99 brings it to < 1e-10 J a tick (tests/test_suite_physics.py).
           A run sets this row for its timestep (`[device] brake_friction_row = "hard"`,
           device/model.py); these values are what `brake_friction_row = "model"` keeps. -->
      <tendon frictionloss="0" armature="1e-5" solimpfriction="0.9999 0.9999 0.001 0.5 2"
              solreffriction="0.0002525 1"/>
    </default>
  </default>

  <tendon>
    <fixed name="brake1" class="brake">
      <joint joint="j1" coef="4"/>
    </fixed>
    <fixed name="brake2" class="brake">
      <joint joint="j2" coef="4"/>
    </fixed>
    <fixed name="brake3" class="brake">
      <joint joint="j1" coef="4"/>
      <joint joint="j2" coef="-4"/>
    </fixed>
    <fixed name="brake4" class="brake">
      <joint joint="j1" coef="4"/>
      <joint joint="j2" coef="4"/>
    </fixed>
  </tendon>

  <worldbody>
    <light name="top_light" pos="0.115 0.1 1" dir="0 0 -1"/>
  </worldbody>
</mujoco>

<mujoco model="coupled_tendon_arm_scene">
  <!-- timestep: 0.25 ms, chosen by benchmarks/timestep_convergence.py (a single contact's peak
       moves 1.4 % on halving it, 3.1 % at 0.5 ms). noslip_iterations: MuJoCo's regularized
       friction lets a "locked" brake creep (4.6 cm/s with both brakes at 1 N m against a 3 N
       push under the default options); ten noslip iterations bring it to nm/s
       (tests/test_physics.py). The brakes' friction row is set for the timestep when a run
       compiles the model (`[device] brake_friction_row`, device/model.py).
       island: off. The two brake rows share joint j1 (brake 2 acts on both joints), so the
       device is one constraint island and MuJoCo's island discovery (on by default since 3.3.6)
       only costs time: 6 % of a run, the same bits (tests/test_solver_shortcuts.py). -->
  <option timestep="0.00025" integrator="implicitfast" noslip_iterations="10" gravity="0 0 -9.81">
    <flag island="disable"/>
  </option>
  <include file="coupled_tendon_arm.xml"/>
  <worldbody>
    <light name="top_light" pos="0 0.1 1" dir="0 0 -1"/>
  </worldbody>
</mujoco>

<mujoco model="coupled_tendon_arm_scene">
  <!-- noslip_iterations: MuJoCo's regularized friction lets a "locked" brake creep
       (4.6 cm/s with both brakes at 1 N m against a 3 N push under the default options);
       ten noslip iterations bring it to 4.6 nm/s (tests/test_physics.py). -->
  <option timestep="0.0005" integrator="implicitfast" noslip_iterations="10" gravity="0 0 -9.81"/>
  <include file="coupled_tendon_arm.xml"/>
  <worldbody>
    <light name="top_light" pos="0 0.1 1" dir="0 0 -1"/>
  </worldbody>
</mujoco>

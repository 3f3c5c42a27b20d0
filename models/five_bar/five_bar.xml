<mujoco model="five_bar">
  <!-- Planar five-bar, hinge axes along z: two serial chains from a common base, closed at the
       handle by an equality `connect`. Chain 1: base joint j1, proximal1, elbow1, distal1, which
       carries the handle. Chain 2: base joint j2, proximal2, elbow2, distal2, whose tip site
       `distal2_tip` the closure pins to the `handle` site. The device's generalized coordinates
       for the brakes are q = (j1, j2), the two base joints; elbow1, elbow2 are passive.
       At qpos = 0 the loop is closed with the handle at (0.115, 0.22) m (the body frames are
       rotated to that pose: proximal1 at 143.72 deg, distal1 at 41.01 deg, proximal2 at
       36.28 deg, distal2 at 138.99 deg from +x; models/five_bar/README.md). Joint angles are
       measured from that home pose. The brakes (tendons) live in the scene files: C differs. -->
  <compiler angle="radian"/>

  <default>
    <default class="five_bar">
      <joint type="hinge" axis="0 0 1" damping="0" limited="false"/>
      <geom type="capsule" size="0.008" contype="0" conaffinity="0" rgba="0.55 0.6 0.68 1"/>
      <site size="0.005" rgba="0.2 0.8 0.2 1"/>
      <default class="base_joint">
        <!-- the joints the brakes act on -->
        <joint/>
      </default>
      <default class="elbow">
        <joint/>
      </default>
      <default class="handle">
        <geom type="sphere" size="0.012" rgba="0.9 0.45 0.1 1"/>
      </default>
      <default class="closure">
        <!-- Loop closure. solref (timeconst, dampratio): timeconst 0.25 ms = 2 x timestep, the
             stiffest MuJoCo accepts without refsafe clamping; solimp (dmin, dmax, width): an
             impedance of 0.9999 makes the regularizer ~1e-4 of the constraint's effective mass,
             so a 3 N handle push opens the loop by ~1e-9 m (tests/test_five_bar_physics.py).
             The defaults (0.02 s, 0.9/0.95) open it by ~0.5 mm under the same push. -->
        <equality solref="0.00025 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- base: the mid-point of the two base joints, 0.06 m apart -->
    <body name="base" pos="0.115 0 0">
      <body name="proximal1" pos="-0.03 0 0" euler="0 0 2.5083715886">
        <joint name="j1" class="base_joint"/>
        <geom name="proximal1_geom" class="five_bar" fromto="0 0 0 0.15 0 0" mass="0.15"/>
        <body name="distal1" pos="0.15 0 0" euler="0 0 -1.7926107973">
          <joint name="elbow1" class="elbow"/>
          <geom name="distal1_geom" class="five_bar" fromto="0 0 0 0.2 0 0" mass="0.12"/>
          <body name="handle" pos="0.2 0 0">
            <geom name="handle_geom" class="handle" mass="0.1"/>
            <site name="handle" class="five_bar" pos="0 0 0"/>
          </body>
        </body>
      </body>
      <body name="proximal2" pos="0.03 0 0" euler="0 0 0.6332210650">
        <joint name="j2" class="base_joint"/>
        <geom name="proximal2_geom" class="five_bar" fromto="0 0 0 0.15 0 0" mass="0.15"/>
        <body name="distal2" pos="0.15 0 0" euler="0 0 1.7926107973">
          <joint name="elbow2" class="elbow"/>
          <geom name="distal2_geom" class="five_bar" fromto="0 0 0 0.2 0 0" mass="0.12"/>
          <site name="distal2_tip" class="five_bar" pos="0.2 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <connect name="closure" class="closure" site1="handle" site2="distal2_tip"/>
  </equality>
</mujoco>

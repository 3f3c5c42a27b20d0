"""The device: MJCF model building and the named `Physics` (`model`), kinematics, brakes and
sensors. Everything here knows the hardware and nothing of controllers or virtual environments."""

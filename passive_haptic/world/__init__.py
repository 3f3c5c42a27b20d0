"""The virtual environment and the operator: what the handle touches and who holds it.

`walls` (plane, circle; `polygon` for polygons, all on `wall_base.Wall`), `operators` (slide,
pullout, profile), `surface_operators` (contour, replay, the workspace's reach) and `hand` (one
`make` for every operator kind). The RL environments over a whole task are
`passive_haptic.environments`.
"""

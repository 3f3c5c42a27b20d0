"""Many runs at once: sweeps over scenario keys, the task suite's leaderboard, the renderable-
stiffness map. Local process pools or a Dask cluster (`sweep`); every run judged by
`passive_haptic.analysis.criteria`."""

"""Benchmarks of the testbed: speed against bare MuJoCo, and measurements of the instrument.

One runner regenerates every output: `python -m benchmarks` (all) or `python -m benchmarks NAME
[NAME ...] [-- ARGS]`; `python -m benchmarks --list` names them. Each output
`benchmarks/NAME.txt` starts with a stamp line (package version, commit, date, MuJoCo version
and the command), so a number can be traced to the code that made it. Nothing here asserts a
time: ratios are printed against a baseline measured in the same run.
"""

"""Studies built from many runs: parameter sweeps and the reproduction of the paper."""

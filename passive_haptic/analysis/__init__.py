"""Analysis of recorded runs: the masks every consumer shares and the metrics."""

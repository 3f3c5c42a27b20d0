"""Experiments that designed and re-tuned the extensions; each prints a table and is run as
`python -m passive_haptic_lab.experiments.NAME` from the repository root. Their outputs
(`NAME.txt`) sit beside them; the notes that read them are `docs/findings/`."""

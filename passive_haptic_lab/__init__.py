"""The research done on the testbed, apart from it: the paper's reproduction report
(`reproduction/`, the `passive-haptic reproduce` command), the studies it rests on, the
measurements behind the report's statements (`analysis/`) and the experiments that designed and
re-tuned the extensions (`experiments/`, each `python -m passive_haptic_lab.experiments.NAME`).

It imports `passive_haptic`; `passive_haptic` never imports it (tests/test_import_layers.py).
"""

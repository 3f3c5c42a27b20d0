# `pre-commit install` once; then ruff and mypy run on every commit (the same checks as .ci/run,
# mypy over the layers that are clean today: see README "Development").
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check
        language: system
        types: [python]
      - id: mypy
        name: mypy (clean layers)
        entry: mypy --follow-imports=silent passive_haptic/sim/runner.py passive_haptic/sim/setup.py passive_haptic/control/fme.py passive_haptic/errors.py passive_haptic/resources.py
        language: system
        pass_filenames: false

# `pre-commit install` once; then ruff and mypy run on every commit (the same checks as .ci/run:
# ruff check, ruff format --check, mypy over the whole package).
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format --check
        entry: ruff format --check
        language: system
        types: [python]
      - id: mypy
        name: mypy (the package)
        entry: mypy --follow-imports=silent passive_haptic passive_haptic_lab
        language: system
        pass_filenames: false

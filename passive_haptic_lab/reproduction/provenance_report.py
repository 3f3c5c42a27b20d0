"""The report's provenance (SPEC §9): one line in its header, a table of the scenario files at
its end. Rendered from `Reproduction.provenance` (data only: no run, no git call here)."""

from __future__ import annotations

from passive_haptic_lab.reproduction.formatting import md_table


def _commit(prov: dict) -> str:
    commit = prov.get("git_commit")
    return f"`{commit}`" if commit else "none (not run from a git checkout)"


def header_lines(prov: dict | None) -> list[str]:
    """The header's provenance sentence (nothing without provenance)."""
    if not prov:
        return []
    seeds = ", ".join(str(s) for s in prov.get("seed", []))
    return [
        f"Provenance: `package_version` {prov.get('package_version')}, `git_commit` "
        f"{_commit(prov)}, `mujoco_version` {prov.get('mujoco_version')}; `seed`: the noise "
        f'seeds {seeds} (see "Noise seeds" below); `overrides`: written in each table, on '
        "top of the shipped scenario file; `scenario_sha256`: the SHA-256 of each scenario "
        "file run, under [Provenance](#provenance).",
        "",
    ]


def section_lines(prov: dict | None) -> list[str]:
    """The closing "Provenance" section: the software and every scenario file's SHA-256."""
    if not prov:
        return []
    files = prov.get("scenario_sha256", {})
    rows = [[f"`{name}`", f"`{digest}`" if digest else "n/a"] for name, digest in files.items()]
    software = (
        f"passive_haptic {prov.get('package_version')}, git commit {_commit(prov)}, MuJoCo "
        f"{prov.get('mujoco_version')}."
    )
    if not rows:
        return ["## Provenance", "", f"{software} No scenario file was run.", ""]
    return [
        "## Provenance",
        "",
        f"{software} The scenario files the runs of this report read (`scenarios/`), by the "
        "SHA-256 of their bytes:",
        "",
        md_table(["scenario", "scenario_sha256"], rows),
        "",
    ]

"""Every recorded signal of a run as a table file: `run --signals FILE.csv|FILE.parquet`.

One row per control tick, one column per scalar signal, the unit in the column's name: a vector
signal `handle_pos_m` becomes `handle_pos_x_m`, `handle_pos_y_m`; per-joint signals take
`joint1`, `joint2` and per-brake signals `brake1`, `brake2` (`brake_torque_brake1_N_m`).
`alpha` and `region` (the `control.force_approximation.REGION_*` code) are dimensionless. CSV values are written
with 17 significant digits (they read back to the same float64); Parquet needs `pyarrow`
(not a dependency: without it, a Parquet name is bad input before the run). Files appear
complete under their name or not at all (`output.files.atomic_path`).

The run's provenance (`output.provenance`), when given, heads a CSV file as `# key: value`
lines (values as JSON) before the column names, and is the key-value metadata of a Parquet
file (the same keys, values as JSON text). `read_csv` skips those lines; pandas needs
`comment="#"`.
"""

from __future__ import annotations

import csv
import itertools
import json
import pathlib

import numpy as np

from passive_haptic.errors import ScenarioError
from passive_haptic.output import provenance as prov_mod
from passive_haptic.output.files import atomic_path, check_target
from passive_haptic.sim.recording import COLUMNS, SIGNALS, Recording

# Longest first: "_m_per_s" before "_s", "_N_m" before "_m".
UNITS = ("_rad_per_s", "_m_per_s", "_N_m", "_rad", "_N", "_m", "_J", "_s")
SUFFIXES = (".csv", ".parquet")


def _axes(name: str) -> tuple[str, str]:
    if name == "q_rad":
        return ("joint1", "joint2")
    if name.startswith(("shaft_rate", "brake_")):
        return ("brake1", "brake2")
    return ("x", "y")


def _split_unit(name: str) -> tuple[str, str]:
    for unit in UNITS:
        if name.endswith(unit):
            return name[: -len(unit)], unit
    return name, ""


def column_names() -> list[str]:
    """The file's columns, in the recording's order."""
    names = []
    for name, width in SIGNALS:
        if width == 1:
            names.append(name)
            continue
        stem, unit = _split_unit(name)
        names += [f"{stem}_{axis}{unit}" for axis in _axes(name)]
    return names


def check_signals_target(path: str | pathlib.Path) -> pathlib.Path:
    """Checks the --signals name before the run (type, folder, pyarrow for Parquet).

    Raises:
      ScenarioError: another suffix, an unwritable place, or Parquet without pyarrow.
    """
    path = pathlib.Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ScenarioError(f"--signals {path}: written as CSV or Parquet; give a .csv or .parquet name")
    check_target(path, option="--signals")
    if suffix == ".parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise ScenarioError(
                f"--signals {path}: Parquet needs pyarrow, which is not "
                "installed; use a .csv name or `pip install pyarrow`"
            ) from None
    return path


def write_signals(path: str | pathlib.Path, rec: Recording, provenance: dict | None = None) -> None:
    """Writes every recorded signal of `rec` to `path` (.csv or .parquet), atomically.

    Args:
      path: the file; its suffix chooses the format.
      rec: the run's recording.
      provenance: the run's `output.provenance.provenance(...)`, written ahead of the CSV
        header as `# key: value` lines, or as Parquet key-value metadata.
    """
    path = check_signals_target(path)
    names = column_names()
    table = rec.table[: rec.n]
    assert (
        table.shape[1]
        == len(names)
        == max((c.stop if isinstance(c, slice) else c + 1) for c in COLUMNS.values())
    )
    with atomic_path(path) as tmp:
        if path.suffix.lower() == ".parquet":
            import pyarrow as pa
            import pyarrow.parquet as pq

            columns = pa.table({n: table[:, i] for i, n in enumerate(names)})
            if provenance:
                columns = columns.replace_schema_metadata(
                    {key: json.dumps(value, default=str) for key, value in provenance.items()}
                )
            pq.write_table(columns, tmp)
        else:
            with tmp.open("w", newline="", encoding="utf-8") as f:
                for line in prov_mod.header_lines(provenance or {}):
                    f.write(line + "\n")
                writer = csv.writer(f)
                writer.writerow(names)
                for row in table:
                    writer.writerow([repr(float(v)) for v in row])


def read_csv(path: str | pathlib.Path) -> dict[str, np.ndarray]:
    """A --signals CSV back as {column: values} (for tests and quick looks); the provenance
    lines at its head are skipped (`output.provenance.read_header` reads them)."""
    with open(path, encoding="utf-8") as f:
        head = sum(1 for _ in itertools.takewhile(lambda line: line.startswith("#"), f))
    with open(path, encoding="utf-8") as f:
        names = next(csv.reader(prov_mod.skip_comments(f)))
    values = np.atleast_2d(np.loadtxt(path, delimiter=",", skiprows=head + 1, dtype=np.float64))
    return {name: values[:, i] for i, name in enumerate(names)}

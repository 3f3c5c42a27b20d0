"""Reading a Rerun trace back (tests, and anyone checking what a trace holds)."""

from __future__ import annotations

import warnings

import numpy as np

TIMELINE = "sim_time"


def read_scalars(path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Reads a trace's scalar series back: {entity: (sim_time_ns (n,), values (n,) or (n, k))},
    time-sorted; k > 1 series of one entity come back as columns (see `series_names`).

    Works on files without a footer too (e.g. a viewer's `--save` of a live stream).
    """
    parts: dict[str, list] = {}
    for chunk in _chunks(path):
        if chunk.is_static or TIMELINE not in chunk.timeline_names:
            continue
        batch = chunk.to_record_batch()
        if "Scalars:scalars" not in batch.schema.names:
            continue
        times = batch.column(TIMELINE).cast("int64").to_numpy()
        column = batch.column("Scalars:scalars")
        values = column.flatten().to_numpy(zero_copy_only=False)
        per_row = np.unique(np.diff(column.offsets.to_numpy()))
        if len(per_row) != 1:
            raise ValueError(f"{path}: {chunk.entity_path}: rows with different series counts")
        if per_row[0] != 1:
            values = values.reshape(len(times), int(per_row[0]))
        parts.setdefault(chunk.entity_path.lstrip("/"), []).append((times, values))
    out = {}
    for entity, pieces in parts.items():
        times = np.concatenate([p[0] for p in pieces])
        values = np.concatenate([p[1] for p in pieces])
        order = np.argsort(times, kind="stable")
        out[entity] = (times[order], values[order])
    return out


def entity_paths(path) -> set[str]:
    """Every entity path in a trace's recording (without the leading '/')."""
    return {chunk.entity_path.lstrip("/") for chunk in _chunks(path)}


def _chunks(path):
    """The chunks of a trace's first recording (a missing footer is not worth a warning here)."""
    import rerun as rr  # only when a trace is read (rerun's import costs ~0.3 s)

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="RRD file has no footer")
        reader = rr.chunk.RrdReader(str(path))
    return reader.stream()

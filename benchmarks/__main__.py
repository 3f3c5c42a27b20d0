"""`python -m benchmarks [NAME ...] [--list] [--print-only] [-- ARGS]`: run benchmarks, stamp outputs.

Every benchmark is a module here with `main()` that prints its table (argparse reads
`sys.argv[1:]`, so extra arguments after `--` go to it). The runner prints the table as it comes
and writes it to `benchmarks/NAME.txt` (under a temporary name, renamed when complete) behind one
stamp line:

    # passive_haptic 0.1.0 · commit 1a2b3c4 · 2026-12-21T15:40Z · mujoco 4.0.1 · python -m benchmarks bench

Run from the repository root (the folder holding `benchmarks/`); no PYTHONPATH is needed.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import importlib
import io
import os
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent

# name: (module, one line on what it measures, rough cost on 2 cores)
BENCHMARKS: dict[str, tuple[str, str, str]] = {
    "bench": ("bench", "arm control loop and whole run against bare mj_step, per controller", "2 min"),
    "bench_five_bar": ("bench_five_bar", "the five-bars (2 and 4 brakes) against bare mj_step", "1 min"),
    "bench_suite": ("bench_suite", "the whole task suite on 2 workers against bare mj_step", "1 min"),
    "sweep_scaling": ("sweep_scaling", "sweep throughput on 1 and 2 workers", "1 min"),
    "trace_overhead": ("trace_overhead", "what a Rerun trace adds to a run", "1 min"),
    "timestep_convergence": (
        "timestep_convergence",
        "first-contact peak and chattering runs at dt against dt/2 (the shipped timesteps)",
        "10 min",
    ),
    "brake_work_table": ("brake_work_table", "per-tick brake work on every suite task × law", "3 min"),
    "fme_m_check": ("fme_m_check", "the m-brake FME in the loop: regions, 1/cos² scaling", "1 min"),
}


class _Tee(io.TextIOBase):
    """Writes to the terminal and keeps a copy."""

    def __init__(self, terminal):
        self.terminal = terminal
        self.copy = io.StringIO()

    def write(self, text: str) -> int:
        self.terminal.write(text)
        self.terminal.flush()
        return self.copy.write(text)

    def flush(self) -> None:
        self.terminal.flush()


def stamp(command: str) -> str:
    """The first line of every output: what made it and when."""
    import mujoco

    from passive_haptic.output import provenance

    commit = provenance.git_commit()
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ")
    return (
        f"# passive_haptic {provenance.package_version()} · commit {commit[:12] if commit else 'none'}"
        f" · {when} · mujoco {mujoco.__version__} · {command}"
    )


def run_one(name: str, extra: list[str], write: bool) -> int:
    module_name, _, _ = BENCHMARKS[name]
    module = importlib.import_module(f"benchmarks.{module_name}")
    command = " ".join(["python -m benchmarks", name, *(["--", *extra] if extra else [])])
    tee = _Tee(sys.stdout)
    argv, sys.argv = sys.argv, [f"benchmarks/{module_name}.py", *extra]
    start = time.perf_counter()
    try:
        with contextlib.redirect_stdout(tee):
            print(stamp(command))
            rc = module.main()
    finally:
        sys.argv = argv
    rc = int(rc or 0)
    print(f"[{name}: {time.perf_counter() - start:.0f} s, exit {rc}]", file=sys.stderr)
    if write and rc == 0:
        out = HERE / f"{name}.txt"
        tmp = out.with_name(out.name + ".part")
        tmp.write_text(tee.copy.getvalue(), encoding="utf-8")
        os.replace(tmp, out)
    return rc


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    extra: list[str] = []
    if "--" in argv:
        cut = argv.index("--")
        argv, extra = argv[:cut], argv[cut + 1 :]
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="benchmarks to run (default: all)")
    parser.add_argument("--list", action="store_true", help="name every benchmark and stop")
    parser.add_argument("--print-only", action="store_true", help="print, do not write NAME.txt")
    args = parser.parse_args(argv)
    if args.list:
        for name, (_, what, cost) in BENCHMARKS.items():
            print(f"{name:22s} {what} (~{cost})")
        return 0
    unknown = [n for n in args.names if n not in BENCHMARKS]
    if unknown:
        print(
            f"python -m benchmarks: error: unknown benchmark {unknown[0]!r}; --list names them",
            file=sys.stderr,
        )
        return 2
    if extra and len(args.names) != 1:
        print("python -m benchmarks: error: arguments after -- need exactly one benchmark", file=sys.stderr)
        return 2
    worst = 0
    for name in args.names or list(BENCHMARKS):
        worst = max(worst, run_one(name, extra, write=not args.print_only))
    return worst


if __name__ == "__main__":
    sys.exit(main())

"""`passive-haptic reproduce [--out docs/reproduction] [--claims 3,4]`: the paper, claim by claim."""

from __future__ import annotations

import sys
import time


def add_parser(sub) -> None:
    p = sub.add_parser("reproduce", help="reproduce the paper claim by claim; write a report with figures")
    p.add_argument(
        "--out",
        default="docs/reproduction",
        metavar="PATH",
        help="report is PATH.md, figures go to PATH/ (default: docs/reproduction)",
    )
    p.add_argument(
        "--claims", metavar="N,N,...", help="only these claim numbers (default: all); the report says so"
    )
    p.set_defaults(func=main)


def main(args) -> int:
    from passive_haptic_lab.reproduction import build

    started = time.perf_counter()

    def progress(message: str) -> None:
        print(f"[{time.perf_counter() - started:6.1f} s] {message}", file=sys.stderr, flush=True)

    build.build(args.out, args.claims, progress)
    return 0

"""`passive-haptic reproduce [--out docs/reproduction] [--claims 3,4]`: the paper, claim by claim."""

from __future__ import annotations

from passive_haptic.studies.reproduction import report


def add_parser(sub) -> None:
    p = sub.add_parser("reproduce",
                       help="reproduce the paper claim by claim; write a report with figures")
    p.add_argument("--out", default="docs/reproduction", metavar="PATH",
                   help="report is PATH.md, figures go to PATH/ (default: docs/reproduction)")
    p.add_argument("--claims", metavar="N,N,...",
                   help="only these claim numbers (default: all); the report says so")
    p.set_defaults(func=report.main)

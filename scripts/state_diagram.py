#!/usr/bin/env python3
"""Draw the task's state diagram from its table (lightgrasp.task.machine.TABLE).

Usage: ``PYTHONPATH=src python scripts/state_diagram.py [--png docs/images/state-machine.png]``
prints the Mermaid text (the block in docs/DESIGN.md) and writes the picture.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lightgrasp.task.machine import mermaid, render_png

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--png", type=Path, default=ROOT / "docs" / "images" / "state-machine.png")
    args = p.parse_args()
    print(mermaid(), end="")
    render_png(args.png)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

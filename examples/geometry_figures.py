"""Render the C-space geometry figures: a round obstacle as wrapping bands on the
torus, a grid path across the seams, and rotation slices of SE(2).

    python examples/geometry_figures.py OUTDIR

Writes ``arm_cspace.png``, ``torus_path.png`` and ``se2_slices.png`` into OUTDIR
(created when missing) and prints their paths. Needs the ``viz`` extra
(``pip install -e ".[viz]"``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cspace_ompl.geometry2d.figures import render_issue_figures


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("outdir", help="folder to write the PNGs into (created when missing)")
    args = parser.parse_args(argv)
    out = Path(args.outdir)
    out.mkdir(parents=True, exist_ok=True)
    for path in render_issue_figures(out):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

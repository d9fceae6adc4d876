"""Sweep three third-party URDF corpora against urdfdom: what it accepts must load here.

The corpora, every plain ``.urdf`` file of each:

* ``erd`` -- the example-robot-data wheel (the test extra):
  ``cmeel.prefix/share/example-robot-data/robots``, ``package://`` resolved
  against ``cmeel.prefix/share``;
* ``pybullet`` -- the ``pybullet_data`` folder of the pybullet 3.2.7 wheel;
* ``rtb`` -- the ``rtbdata`` folder of the Robotics Toolbox's ``rtb-data`` wheel.
  Its packages sit in its ``xacro`` folder, some under other names than their
  URDFs use (``package://kuka_kr16_support/...`` is ``xacro/kuka_description/
  kuka_kr16``, ``abb_irb140_support`` is ``xacro/abb_irb140_description``), so
  the sweep makes a package root of symbolic links with the names the files
  use (:func:`rtb_package_links`), as a ROS workspace would have them.

The last two are fetched with ``pip download --no-deps`` into ``--cache``
(default ``benchmarks/out/corpus/``) and unzipped there, once.

Per file: urdfdom's ``check_urdf`` (the ``cmeel-urdfdom`` wheel, in the test
extra) says whether it accepts it; ``load_robot`` loads it here (the
``QuirkWarning`` lines are counted, not shown); yourdfpy parses the bytes the
model hands it (the naive baseline's and the FK tests' reference); and the
robot plans a small motion in an empty world with ``self_collision: auto``
(``tests/corpus_cases.py``, as ``tests/test_corpus.py`` does; a robot without
movable joints plans on a floating base).

Printed per corpus: files, accepted by urdfdom, loaded here, yourdfpy parses,
planned here; then every file urdfdom accepts that does not load here, with the
reason, and every internal error (any exception but a ``CspaceError``, and an
``InputError`` "bad argument" from the API guard, which can hide one).

Target: of the files urdfdom accepts, every one except a file with a missing
mesh loads here.

Run:  python benchmarks/corpus_sweep.py [--corpus erd --corpus pybullet ...]
      [--no-plan] [--time 5] [--json]
"""

from __future__ import annotations

import argparse
import io
import json
import subprocess
import sys
import time
import traceback
import warnings
import zipfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from corpus_cases import (  # noqa: E402
    ERD,
    SHARE,
    WORKSPACE,
    matching_srdf,
    plan_small_motion,
    urdfdom_accepts,
)

#: The downloaded wheels: (pip requirement, folder of the wheel to unzip).
WHEELS = {"pybullet": ("pybullet==3.2.7", "pybullet_data"), "rtb": ("rtb-data", "rtbdata")}


@dataclass
class Row:
    """One file's outcome."""

    file: str
    urdfdom: bool
    loaded: bool = False
    yourdfpy: bool = False
    planned: bool | None = None  # None: not tried
    reason: str = ""  # why not loaded / not planned
    quirks: int = 0
    internal: str = ""  # an internal error's one-line summary


@dataclass
class Corpus:
    name: str
    folder: Path
    package_roots: list[Path]
    rows: list[Row] = field(default_factory=list)


def fetch(name: str, cache: Path) -> Path:
    """The unzipped data folder of wheel ``name``, downloaded into ``cache`` once."""
    req, top = WHEELS[name]
    dest = cache / name
    if (dest / top).is_dir():
        return dest / top
    cache.mkdir(parents=True, exist_ok=True)
    prefix = req.split("==")[0].replace("-", "_")
    wheels = sorted(cache.glob(f"{prefix}-*.whl"))
    if not wheels:
        print(f"downloading {req} into {cache} ...", file=sys.stderr)
        subprocess.run(
            [sys.executable, "-m", "pip", "download", "--no-deps", "-q", req, "-d", str(cache)],
            check=True,
        )
        wheels = sorted(cache.glob(f"{prefix}-*.whl"))
    with zipfile.ZipFile(wheels[-1]) as zf:
        # extract() drops absolute paths and ".." parts, so members stay under dest
        for member in zf.namelist():
            if member.startswith(top + "/"):
                zf.extract(member, dest)
    return dest / top


def rtb_package_links(data: Path, dest: Path) -> Path:
    """A folder of links ``NAME -> package folder`` for the packages rtb-data renamed.

    ``NAME_support`` (or NAME) is the folder ``NAME`` or ``NAME_description``, or,
    for ``kuka_X_support``, ``kuka_description/kuka_X``, wherever it is under
    ``xacro``. Names found as folders already are left alone.
    """
    import re

    dest.mkdir(parents=True, exist_ok=True)
    xacro = data / "xacro"
    names = set()
    for f in data.rglob("*.urdf"):
        names |= set(re.findall(r"package://([A-Za-z0-9_\-]+)/", f.read_text(errors="replace")))
    for name in sorted(names):
        if (xacro / name).is_dir() or (dest / name).exists():
            continue
        stem = name.removesuffix("_support")
        wanted = {stem, stem + "_description"}
        for d in sorted(xacro.rglob("*")):
            if d.is_dir() and d.name in wanted:
                (dest / name).symlink_to(d.resolve(), target_is_directory=True)
                break
    return dest


def corpora(names: list[str], cache: Path) -> list[Corpus]:
    out = []
    for name in names:
        if name == "erd":
            if not ERD.is_dir():
                sys.exit("example-robot-data is not installed: pip install -e .[test]")
            out.append(Corpus("example-robot-data", ERD, [SHARE]))
        elif name == "pybullet":
            data = fetch("pybullet", cache)
            out.append(Corpus("pybullet_data 3.2.7", data, [data]))
        else:
            data = fetch("rtb", cache)
            links = rtb_package_links(data, cache / "rtb" / "packages")
            out.append(Corpus("rtb-data", data, [data / "xacro", links]))
    return out


def _summary(exc: BaseException) -> str:
    """``Type: message (at file:line)`` of the innermost frame of our code."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if "cspace_ompl" in f.filename]
    where = f" (at {Path(frames[-1].filename).name}:{frames[-1].lineno})" if frames else ""
    return f"{type(exc).__name__}: {str(exc)[:200]}{where}"


def _is_guarded_bug(exc: BaseException) -> bool:
    """An InputError the API guard made from a library exception may be our own bug."""
    from cspace_ompl.errors import InputError

    return isinstance(exc, InputError) and "bad argument (" in exc.message


def sweep_file(path: Path, corpus: Corpus, plan: bool, plan_time: float) -> Row:
    """urdfdom, load, yourdfpy and plan one file (no exception escapes)."""
    import yourdfpy

    import cspace_ompl as co
    from cspace_ompl.robot import load_robot

    row = Row(str(path.relative_to(corpus.folder)), urdfdom_accepts(path))
    kw = {"package_roots": corpus.package_roots, "workspace": WORKSPACE}
    try:
        with warnings.catch_warnings(record=True) as rec:
            warnings.simplefilter("always", co.QuirkWarning)
            model = load_robot(path, **kw)
        row.quirks = sum(issubclass(w.category, co.QuirkWarning) for w in rec)
        row.loaded = True
    except co.CspaceError as exc:
        row.reason = exc.message
        if _is_guarded_bug(exc):
            row.internal = "load: " + _summary(exc)
        return row
    except Exception as exc:  # an internal error is what this looks for
        row.reason, row.internal = "internal error", "load: " + _summary(exc)
        return row
    try:
        yourdfpy.URDF.load(
            io.BytesIO(model._data.data),
            build_scene_graph=True,
            load_meshes=False,
            load_collision_meshes=False,
        )
        row.yourdfpy = True
    except Exception as exc:
        row.reason = f"yourdfpy: {type(exc).__name__}: {str(exc)[:150]}"
    if not plan:
        return row
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", co.QuirkWarning)
            if model.dof == 0:
                model = load_robot(path, base="se3", **kw)
            row.planned, why = plan_small_motion(model, matching_srdf(path), plan_time)
        if not row.planned:
            row.reason = why
    except co.CspaceError as exc:
        row.planned, row.reason = False, exc.message
        if _is_guarded_bug(exc):
            row.internal = "plan: " + _summary(exc)
    except Exception as exc:
        row.planned, row.reason, row.internal = False, "internal error", "plan: " + _summary(exc)
    return row


def report(c: Corpus) -> dict:
    rows = c.rows
    acc = [r for r in rows if r.urdfdom]
    return {
        "corpus": c.name,
        "files": len(rows),
        "urdfdom": len(acc),
        "loaded": sum(r.loaded for r in rows),
        "loaded_of_urdfdom": sum(r.loaded for r in acc),
        "yourdfpy": sum(r.yourdfpy for r in rows),
        "planned": sum(bool(r.planned) for r in rows),
        "internal": sum(bool(r.internal) for r in rows),
        "quirky": sum(r.quirks > 0 for r in rows),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--corpus", action="append", choices=("erd", "pybullet", "rtb"), help="default: all"
    )
    ap.add_argument("--cache", type=Path, default=ROOT / "benchmarks" / "out" / "corpus")
    ap.add_argument("--no-plan", action="store_true", help="urdfdom, load and yourdfpy only")
    ap.add_argument("--time", type=float, default=5.0, help="planning time per robot (s)")
    ap.add_argument("--json", action="store_true", help="print one JSON object at the end")
    args = ap.parse_args(argv)
    import logging

    logging.getLogger("yourdfpy").setLevel(logging.ERROR)  # its per-file notes on mimics
    warnings.simplefilter("ignore", UserWarning)  # mesh repairs; quirks are counted per file
    t0 = time.perf_counter()
    todo = corpora(args.corpus or ["erd", "pybullet", "rtb"], args.cache)
    for c in todo:
        files = sorted(c.folder.rglob("*.urdf"))
        for i, f in enumerate(files, 1):
            c.rows.append(sweep_file(f, c, not args.no_plan, args.time))
            if i % 50 == 0 or i == len(files):
                print(f"{c.name}: {i}/{len(files)} files", file=sys.stderr, flush=True)
    wall = time.perf_counter() - t0
    stats = [report(c) for c in todo]
    if args.json:
        print(
            json.dumps(
                {
                    "corpora": stats,
                    "rows": {c.name: [asdict(r) for r in c.rows] for c in todo},
                    "wall_s": wall,
                }
            )
        )
        return 0
    head = ("corpus", "files", "urdfdom", "loaded", "of urdfdom", "yourdfpy", "planned", "quirky")
    table = [head] + [
        (
            s["corpus"],
            *(
                str(s[k])
                for k in ("files", "urdfdom", "loaded", "loaded_of_urdfdom", "yourdfpy", "planned")
            ),
            str(s["quirky"]),
        )
        for s in stats
    ]
    widths = [max(len(r[i]) for r in table) for i in range(len(head))]
    for r in table:
        print("  ".join(x.rjust(w) if j else x.ljust(w) for j, (x, w) in enumerate(zip(r, widths))))
    print(f"({wall:.0f} s; 'quirky': loaded with at least one QuirkWarning)")
    for c in todo:
        refused = [r for r in c.rows if r.urdfdom and not r.loaded]
        print(f"\n{c.name}: {len(refused)} accepted by urdfdom, not loaded here")
        for r in refused:
            print(f"  {r.file}: {r.reason}")
        lenient = [r for r in c.rows if r.loaded and not r.urdfdom]
        print(f"{c.name}: {len(lenient)} loaded here, refused by urdfdom")
        for r in lenient:
            print(f"  {r.file}")
        unplanned = [r for r in c.rows if r.loaded and r.planned is False]
        print(f"{c.name}: {len(unplanned)} loaded, not planned")
        for r in unplanned:
            print(f"  {r.file}: {r.reason[:200]}")
        bad = [r for r in c.rows if r.internal or (r.loaded and not r.yourdfpy)]
        print(f"{c.name}: {len(bad)} internal errors (ours or yourdfpy's)")
        for r in bad:
            print(f"  {r.file}: {r.internal or r.reason}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

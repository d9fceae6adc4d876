"""No identical runs of six or more normalised lines across the package (issue 28).

The rule (``tools/arch_metrics.py``, :func:`duplicates`): lines are stripped; blank
lines, comment-only lines, docstrings, import statements, ``def`` signatures and
``__all__`` are dropped (pylint R0801's defaults); every maximal run of at least six
consecutive lines found twice is one pair. ``KNOWN`` lists the pairs that remain,
each with its reason; the list may only shrink (issue 28's Target: at most one).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("arch_metrics", REPO / "tools" / "arch_metrics.py")
metrics = importlib.util.module_from_spec(_spec)
sys.modules["arch_metrics"] = metrics
_spec.loader.exec_module(metrics)

#: Remaining pairs as (file a, file b, run length), each with its reason.
KNOWN: dict[tuple[str, str, int], str] = {
    (
        "cspace_ompl/collision/_kernels.py",
        "cspace_ompl/collision/_kernels.py",
        7,
    ): "the box and the capsule obstacle loops of a numba kernel end alike; a shared "
    "helper would be one more call in the inner loop (the kernels split of issue 28 item 2 "
    "may merge them)",
    (
        "cspace_ompl/collision/_kernels.py",
        "cspace_ompl/collision/_kernels.py",
        8,
    ): "the point-cloud kernel records an unsure (shape, cloud element) hit in its sphere "
    "and its convex-part branches alike; an inline helper belongs to the kernels split",
}


def _key(d) -> tuple[str, str, int]:
    return (d.a[0], d.b[0], d.lines)


def test_no_identical_duplicate_runs():
    found = metrics.duplicates()
    unknown = [str(d) for d in found if _key(d) not in KNOWN]
    assert unknown == [], "identical runs (factor them out):\n" + "\n".join(unknown)
    assert len(found) <= len(KNOWN)


def test_known_duplicates_still_exist():
    assert set(KNOWN) <= {_key(d) for d in metrics.duplicates()}


def test_the_finder_can_fail(tmp_path):
    """A six-line run found twice (comments, blank lines and indentation aside), and
    no pair for a five-line run, a repeated import block or twin signatures."""
    body = [f"x{i} = compute({i}, y)" for i in range(6)]
    a = "def f(y):\n" + "".join(f"    {s}\n" for s in body) + "    return x0\n"
    b = (
        "import os\nimport sys\n\n"
        "def g(y):\n    # a comment\n    if y:\n"
        + "".join(f"        {s}\n\n" for s in body)
        + "    return x1\n"
    )
    (tmp_path / "a.py").write_text("import os\nimport sys\n\n" + a)
    (tmp_path / "b.py").write_text(b)
    (tmp_path / "c.py").write_text("def f(y):\n" + "".join(f"    {s}\n" for s in body[:5]))
    pairs = metrics.duplicates(tmp_path)
    assert len(pairs) == 1
    assert pairs[0].lines == 6 and pairs[0].a[0].endswith("a.py") and pairs[0].b[0].endswith("b.py")

"""The fast checker's kernels as they were before the kernel restructure, for the
old-versus-new benchmarks (``bench_kernels.py``, ``bench_dispatch.py --old``).

They are read from git history (main at :data:`OLD_REV`) into
``benchmarks/out/_kernels_v1.py`` rather than kept as a second copy in the tree. Their
entry points take the old argument lists; the new packed buffers still hold every old
slot at the old numbers (``F``, ``I``, ``B``, with ``T`` a view of ``I``'s head and the
old scratch buffers ``SF``, ``SB`` being ``F`` and ``B``).
"""

from __future__ import annotations

import importlib
import subprocess
import sys
from pathlib import Path

#: The last commit with the old kernels.
OLD_REV = "7797e49"
_SOURCE = "cspace_ompl/collision/_kernels.py"
_ROOT = Path(__file__).resolve().parents[1]
_OUT = _ROOT / "benchmarks" / "out" / "_kernels_v1.py"


def load_old_kernels():
    """The old kernel module (compiled by numba on first use, cached beside the file)."""
    if not _OUT.exists():
        try:
            text = subprocess.run(
                ["git", "-C", str(_ROOT), "show", f"{OLD_REV}:{_SOURCE}"],
                check=True, capture_output=True, text=True,
            ).stdout  # fmt: skip
        except (OSError, subprocess.CalledProcessError) as exc:
            sys.exit(f"old kernels: cannot read {OLD_REV}:{_SOURCE} from git ({exc}); "
                     "run the benchmark inside a clone with its history")  # fmt: skip
        text = text.replace("from ._codes import", "from cspace_ompl.collision._codes import")
        _OUT.parent.mkdir(parents=True, exist_ok=True)
        _OUT.write_text(text, encoding="utf-8")
    # a real import (numba's on-disk cache re-imports the module by name)
    if str(_OUT.parent) not in sys.path:
        sys.path.insert(0, str(_OUT.parent))
    return importlib.import_module("_kernels_v1")

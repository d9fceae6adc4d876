"""``python -m cspace_ompl.cli``: the same as the ``cspace-ompl`` command."""

import sys

from . import main

sys.exit(main())

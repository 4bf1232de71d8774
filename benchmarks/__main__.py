"""``python -m benchmarks [--quick] [--json PATH]``: see :mod:`benchmarks.runner`."""

import sys

from .runner import main

sys.exit(main())

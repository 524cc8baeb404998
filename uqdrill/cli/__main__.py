"""``python -m uqdrill.cli ...``: the ``uqdrill`` command without the console script."""

import sys

from uqdrill.cli import main

sys.exit(main())

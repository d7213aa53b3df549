"""``python -m freepiston.limit_cycle ...`` = ``freepiston limit-cycle ...``."""

import sys

from ..cli import main

raise SystemExit(main(["limit-cycle", *sys.argv[1:]]))

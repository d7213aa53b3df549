"""``python -m freepiston.cli ...`` = ``freepiston ...``."""

import sys

from . import main

sys.exit(main())

"""``python -m islider_rs.cli``."""

import sys

from .entry import main

sys.exit(main())

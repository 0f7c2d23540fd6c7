"""``python3 -m diffagg.bench``."""

import sys

from .cli import main

sys.exit(main())

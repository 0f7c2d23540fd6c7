"""``python -m diffagg``: the command-line interface (same as the ``diffagg`` script)."""

from .cli import main

raise SystemExit(main())

"""``python -m deltamush_usd``: the command line (see :mod:`deltamush_usd.cli`)."""

import sys

from deltamush_usd.cli import main

sys.exit(main())

"""``python -m riverice.cli``: the ``riverice`` command without an installed entry point."""

import sys

from riverice.cli import main

sys.exit(main())

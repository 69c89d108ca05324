"""``python -m riverice.cli ...``: the same as the ``riverice`` command."""

import sys

from riverice.cli import main

sys.exit(main())

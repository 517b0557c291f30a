"""``python -m wbc_kick.cli``: the same as the ``wbc-kick`` command."""

import sys

from wbc_kick.cli.main import main

sys.exit(main())

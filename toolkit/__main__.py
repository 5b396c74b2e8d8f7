"""``python -m toolkit`` runs the ``btgen`` command."""

import sys

from .cli import main

sys.exit(main())

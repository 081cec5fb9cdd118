"""``python -m zfl_analysis``: the ``zfl-analysis`` command."""
import sys

from .cli import main

sys.exit(main())

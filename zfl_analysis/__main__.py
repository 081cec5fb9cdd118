"""``python -m zfl_analysis``: the ``zfl-analysis`` command."""
import sys

from .cli import main

if __name__ == "__main__":    # not on import (e.g. by the API reference)
    sys.exit(main())

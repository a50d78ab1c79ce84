"""``python -m opspace``: the same as the ``opspace`` command."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())

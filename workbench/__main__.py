"""``python -m workbench`` is the ``railwb`` command line."""
import sys

from .cli import main

sys.exit(main())

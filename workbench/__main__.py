"""``python -m workbench`` is the ``railwb`` command line."""
import sys

from workbench.app.cli import main

sys.exit(main())

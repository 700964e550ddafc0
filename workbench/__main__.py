"""``python -m workbench`` is the ``railwb`` command line."""
import sys

from workbench.app.entry import main

sys.exit(main())

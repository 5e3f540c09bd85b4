"""``python -m uavplan`` is the ``uavplan`` command."""

import sys

from uavplan.cli import main

sys.exit(main())

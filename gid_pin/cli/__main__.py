"""python -m gid_pin.cli: the same as gid-sim."""

import sys

from . import main

sys.exit(main())

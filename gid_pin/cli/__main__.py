"""python -m gid_pin.cli: the same as gid-sim."""

import sys

from .gid_sim import main

sys.exit(main())

"""`python -m passive_haptic`: the command line."""

import sys

from passive_haptic.cli.app import main

sys.exit(main())

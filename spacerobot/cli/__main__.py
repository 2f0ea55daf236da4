"""Run the command-line interface: ``python -m spacerobot.cli ...``."""

import sys

from . import main

sys.exit(main())

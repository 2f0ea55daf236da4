"""Run the command-line interface: ``python -m spacerobot ...``."""

import sys

from .cli import main

sys.exit(main())

"""Run the command-line interface: ``python -m spacerobot ...``."""

import sys

try:
    from .cli import main
except KeyboardInterrupt:  # Ctrl-C while starting up: no traceback
    sys.stderr.write("spacerobot: interrupted\n")
    sys.exit(130)

sys.exit(main())

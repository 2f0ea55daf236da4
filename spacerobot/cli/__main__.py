"""Run the command-line interface: ``python -m spacerobot.cli ...``."""

import sys

try:
    from . import main
except KeyboardInterrupt:  # Ctrl-C while starting up: no traceback
    sys.stderr.write("spacerobot: interrupted\n")
    sys.exit(130)

sys.exit(main())

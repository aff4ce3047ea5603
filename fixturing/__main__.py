"""Entry point for ``python -m fixturing``."""

import os
import sys

try:
    from fixturing.cli import main

    code = main()
except KeyboardInterrupt:  # Ctrl-C before the command line took over
    sys.stderr.write("interrupted: no output was written\n")
    code = 130
if code == 130:
    # A Ctrl-C that Python code run by FreeCAD's C++ did not handle makes the
    # interpreter end by SIGINT instead of with this exit code: end here.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(130)
raise SystemExit(code)

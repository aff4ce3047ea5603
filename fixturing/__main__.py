"""Entry point for ``python -m fixturing``."""

from fixturing.cli import main

raise SystemExit(main())

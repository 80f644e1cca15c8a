"""``python -m mecatrail.cli``."""

from mecatrail.cli import main

raise SystemExit(main())

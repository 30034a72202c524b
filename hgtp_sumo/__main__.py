"""``python -m hgtp_sumo`` == ``hgtp-sumo``."""

from .cli import main

raise SystemExit(main())

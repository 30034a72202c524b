"""``python -m hgtp_sumo`` == ``hgtp-sumo``."""

try:
    from .cli import main
except KeyboardInterrupt:  # Ctrl-C while the command line module itself is imported
    import sys

    print("interrupted", file=sys.stderr)
    raise SystemExit(130) from None

raise SystemExit(main())

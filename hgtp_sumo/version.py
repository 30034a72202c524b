"""The package's version (recorded in every value table it builds)."""

__version__ = "0.1.0"

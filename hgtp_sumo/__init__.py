"""hgtp_sumo: hierarchical game-theoretic planning (Fisac et al., ICRA 2019) in SUMO.

Layers (DESIGN.md): ``cli`` -> ``batch`` -> ``sim`` -> ``policies`` -> ``tactical`` -> ``strategic``,
all over the leaf modules ``config``, ``types``, ``road``, ``geometry`` and ``dynamics``.
Importing the package has no side effects and does not import libsumo.
"""

__version__ = "0.1.0"

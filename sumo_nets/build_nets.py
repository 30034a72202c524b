#!/usr/bin/env python3
"""Regenerate every ``<name>.net.xml`` in this folder from its ``<name>.nod.xml`` + ``<name>.edg.xml``
(+ ``<name>.con.xml`` when present: explicit lane connections, e.g. the on-ramp's ending lane).

Needs ``netconvert``, which ships only with the ``eclipse-sumo`` wheel
(``pip install eclipse-sumo==1.28.0``); the runtime and the tests need libsumo alone, so the
generated nets are committed. ``--offset.disable-normalization`` keeps the plain-source
coordinates (without it SUMO shifts the lanes, docs/sumo.md, 'Packages and nets').

Usage: ``python sumo_nets/build_nets.py`` (from anywhere).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _netconvert() -> str:
    exe = shutil.which("netconvert")
    if exe:
        return exe
    try:
        import sumo  # the eclipse-sumo wheel

        return str(Path(sumo.SUMO_HOME) / "bin" / "netconvert")
    except ImportError:
        sys.exit("netconvert not found: pip install eclipse-sumo==1.28.0")


def main() -> None:
    exe = _netconvert()
    for nod in sorted(HERE.glob("*.nod.xml")):
        name = nod.name[: -len(".nod.xml")]
        edg = HERE / f"{name}.edg.xml"
        out = HERE / f"{name}.net.xml"
        cmd = [
            exe,
            "--node-files", nod.name,
            "--edge-files", edg.name,
            *(["--connection-files", con.name] if (con := HERE / f"{name}.con.xml").is_file() else []),
            "--output-file", out.name,
            "--offset.disable-normalization", "true",
            "--no-turnarounds", "true",
            "--no-warnings", "true",
        ]
        # Relative names keep machine paths out of the committed net header.
        subprocess.run(cmd, check=True, cwd=HERE)
        print(f"wrote {out.relative_to(HERE.parent)}")


if __name__ == "__main__":
    main()

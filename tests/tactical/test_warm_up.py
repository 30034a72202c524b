"""A replan compiles nothing: the planner's warm-up compiles (or loads from numba's cache) every
kernel its replans use, so no replan's wall-clock deadline ever includes a JIT compile. If one
did, the first replan of a takeover would fall back or not depending on whether numba's cache
held the kernel, and the same takeover would drive two ways."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

# Runs in a fresh interpreter: in the test process earlier tests have compiled the kernels already.
_SCRIPT = r"""
import json, sys
import libsumo
from numba.core.registry import CPUDispatcher
from hgtp_sumo import Controller
from hgtp_sumo.tactical import planner as P

def overloads():
    return {f"{name}.{k}": len(v.overloads) for name, mod in list(sys.modules.items()) if name.startswith("hgtp_sumo")
            for k, v in list(vars(mod).items()) if isinstance(v, CPUDispatcher)}

new, plain = [], P.TacticalPlanner.plan
def plan(self, *a, **k):
    before = overloads()
    r = plain(self, *a, **k)
    after = overloads()
    new.append(sorted(n for n in after if after[n] != before.get(n, 0)))
    return r
P.TacticalPlanner.plan = plan
libsumo.start(["sumo", "-c", sys.argv[1], "--no-step-log", "true"])
ctl = Controller.from_config(None, ego_id=sys.argv[2])
for _ in range(600):
    ctl.step(libsumo)
    if len(new) >= 3:
        break
    libsumo.simulationStep()
libsumo.close()
print(json.dumps(new))
"""


def test_the_first_replans_of_a_takeover_compile_no_kernel(tmp_path):
    cfg = REPO / "sumo_nets" / "osm_exit_entry.sumocfg"
    proc = subprocess.run([sys.executable, "-c", _SCRIPT, str(cfg), "exit.2"], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    compiled = json.loads(proc.stdout.strip().splitlines()[-1])
    assert len(compiled) >= 3  # the ego was taken over and replanned
    assert compiled == [[]] * len(compiled), compiled

"""Ray batches without a shared disk: a two-node Ray cluster on this machine (``ray start --head``
and ``ray start --address``, each node with its own temp dir) runs a sweep, and a run's task gets
its run as data only (no path of the driver's), runs where the driver's files are gone, and
returns the same run folder as the local backend."""

from __future__ import annotations

import json
import os
import pickle
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import yaml

from batch_results import results_table
from hgtp_sumo.config.sweep import load_sweep
from hgtp_sumo.runner.batch import run_batch
from hgtp_sumo.runner.remote import DRIVER_FILES, execute_payload, make_payload, run_inputs, write_outcome

REPO = Path(__file__).resolve().parents[2]
SMOKE = REPO / "scenarios" / "smoke.yaml"
RAY = Path(sys.executable).with_name("ray")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _nodes_alive(address: str, env: dict) -> int:
    code = f"import ray; ray.init(address={address!r}, log_to_driver=False); print(len([n for n in ray.nodes() if n['Alive']]))"
    try:
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=30)
    except subprocess.TimeoutExpired:  # a node still starting may not answer: ask again
        return 0
    return int(r.stdout.strip().splitlines()[-1]) if r.returncode == 0 and r.stdout.strip() else 0


@pytest.fixture(scope="module")
def two_node_cluster(tmp_path_factory):
    """The address of a Ray cluster of two nodes on this machine, one CPU each; both nodes are
    killed (their whole process groups) when the module's tests are done, whatever happened.
    The nodes' temp dirs are short paths of their own: Ray's sockets live there and an AF_UNIX
    path may not exceed 107 bytes (pytest's folders, more so under pytest-xdist, are longer)."""
    tmp = Path(tempfile.mkdtemp(prefix="hgtp-ray-"))
    port = _free_port()
    address = f"127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]),
               RAY_USAGE_STATS_ENABLED="0", MPLBACKEND="Agg")
    common = ["--block", "--num-cpus=1", "--node-ip-address=127.0.0.1", "--disable-usage-stats"]
    procs: list[subprocess.Popen] = []

    def wait_for(nodes: int, name: str) -> None:
        while _nodes_alive(address, env) < nodes:
            log = (tmp / f"{name}.log").read_text()[-2000:]
            assert procs[-1].poll() is None, f"ray start {name} exited: {log}"
            assert time.monotonic() < deadline, log
            time.sleep(0.5)

    def start(args: list[str], name: str) -> None:
        (tmp / name).mkdir()
        procs.append(subprocess.Popen([str(RAY), "start", *args, *common, f"--temp-dir={tmp / name}"], env=env,
                                      stdout=open(tmp / f"{name}.log", "w"), stderr=subprocess.STDOUT,
                                      start_new_session=True))

    try:
        start(["--head", f"--port={port}", "--include-dashboard=false"], "head")
        deadline = time.monotonic() + 150
        wait_for(1, "head")
        start([f"--address={address}"], "node2")
        wait_for(2, "node2")
        yield address
    finally:
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for p in procs:
            p.wait(timeout=30)
        shutil.rmtree(tmp, ignore_errors=True)


def _sweep(tmp_path: Path, smoke: Path, name: str, count: int) -> Path:
    data = {"name": name, "scenarios": [str(smoke)], "seeds": {"count": count},
            "perturb": {"humans.0.start.s_m": {"uniform": [-3.0, 3.0]}}}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _short_smoke(folder: Path) -> Path:
    """The smoke scenario, 1 s long, with its net beside it (a folder the test may delete)."""
    folder.mkdir(parents=True)
    shutil.copy(REPO / "sumo_nets" / "highway2.net.xml", folder / "highway2.net.xml")
    data = yaml.safe_load(SMOKE.read_text())
    data["simulation"]["duration_s"] = 1.0
    data["road"]["net"] = "highway2.net.xml"
    path = folder / "smoke.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_two_node_cluster_runs_the_sweep_on_both_nodes_and_every_result_arrives(two_node_cluster, tmp_path: Path):
    sweep = load_sweep(_sweep(tmp_path, _short_smoke(tmp_path / "src"), "two_nodes", 2))
    out = tmp_path / "ray"
    res = run_batch(sweep, out, workers=2, backend="ray", ray_address=two_node_cluster, progress=False)
    assert res.counts()["ok"] == 2
    nodes = set()
    for spec in sweep.runs:
        run_dir = out / "runs" / spec.run_name
        result = json.loads((run_dir / "result.json").read_text())
        assert result["status"] == "ok"
        nodes.add(result["node_id"])
        for name in ("trajectory.csv", "metrics.json", "episode.npz"):
            assert (run_dir / name).stat().st_size > 0, name
        assert json.loads((run_dir / "metrics.json").read_text())["trajectory_hash"] == result["metrics"]["trajectory_hash"]
    assert len(nodes) == 2 and all(len(n) > 8 for n in nodes), nodes  # the runs landed on both nodes
    assert not list(out.rglob("*.tmp"))
    local = run_batch(sweep, tmp_path / "local", workers=2, progress=False, warm=False)
    assert results_table(out) == results_table(local.out_dir)


def test_a_task_is_given_no_driver_path_and_runs_where_the_driver_files_are_gone(tmp_path: Path, monkeypatch):
    src = tmp_path / "driver_side"
    sweep = load_sweep(_sweep(tmp_path, _short_smoke(src), "no_paths", 1))
    local = run_batch(sweep, tmp_path / "local", progress=False, warm=False)
    (spec,) = sweep.runs
    payload = make_payload(spec, timeout_s=120.0)
    blobs = tuple(inp.source.read_bytes() for inp in run_inputs(spec))  # read by the driver
    sent = pickle.dumps((payload, blobs))
    for driver_path in (str(tmp_path), str(REPO), str(Path.home())):
        assert driver_path.encode() not in sent, driver_path
    assert [key for key, _ in payload.inputs] == ["road.net"]

    shutil.rmtree(src)  # the task's machine has none of the driver's files ...
    elsewhere = tmp_path / "worker_cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # ... and another working folder
    outcome = execute_payload(payload, blobs)
    assert outcome.result["status"] == "ok", outcome.result.get("reason")
    assert not (set(outcome.files) & DRIVER_FILES)
    assert {"trajectory.csv", "metrics.json", "episode.npz"} <= set(outcome.files)
    assert list(elsewhere.iterdir()) == []  # the task left nothing behind in its working folder

    run_dir = tmp_path / "driver_out" / spec.run_name
    write_outcome(outcome, spec, run_dir)
    local_dir = local.out_dir / "runs" / spec.run_name
    assert (run_dir / "trajectory.csv").read_bytes() == (local_dir / "trajectory.csv").read_bytes()
    got = json.loads((run_dir / "result.json").read_text())["metrics"]
    want = json.loads((local_dir / "result.json").read_text())["metrics"]
    got.pop("wall_s"), want.pop("wall_s")
    assert got == want


def test_the_task_side_loads_no_configuration_numpy_or_numba():
    """What a Ray worker imports to run a batch task (the task function's module, the payload's
    and the child's process handling) leaves the heavy modules to each run's child process."""
    code = ("import sys, pickle; import hgtp_sumo.runner.ray_backend as rb, hgtp_sumo.runner.remote as rm;"
            " import hgtp_sumo.runner.child_run, hgtp_sumo.sim.isolation;"
            " pickle.loads(pickle.dumps((rb._task, rm.execute_payload)));"
            " print(' '.join(sorted(m for m in sys.modules if m.split('.')[0] in ('numpy', 'numba', 'pydantic', 'libsumo')"
            " or m.startswith('hgtp_sumo.config'))))")
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=REPO, check=True)
    assert out.stdout.strip() == "", out.stdout



def test_a_local_ray_runs_its_tasks_and_their_children_at_the_drivers_priority():
    """Ray's workers would run at niceness 15 (under every other process of the machine); the
    batch's local instance keeps them, and the run's child each starts, at the driver's."""
    from hgtp_sumo.runner.ray_backend import ray_instance

    def niceness_of_task_and_child() -> tuple[int, int]:  # defined here: sent to the worker by value
        import os
        import subprocess
        import sys

        child = subprocess.run([sys.executable, "-c", "import os; print(os.nice(0))"], capture_output=True, text=True,
                               check=True)
        return os.nice(0), int(child.stdout)

    with ray_instance(1, None) as ray:
        got = ray.get(ray.remote(num_cpus=1)(niceness_of_task_and_child).remote())
    assert got == (os.nice(0), os.nice(0))

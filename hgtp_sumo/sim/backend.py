"""Which SUMO a session talks to: libsumo in-process (the default) or TraCI over a socket.

Both expose one API -- ``api.vehicle``, ``api.simulation``, ``api.gui``, ``api.polygon`` with the
same functions (docs/sumo.md, 'libsumo and TraCI') -- so the session (:mod:`hgtp_sumo.sim.session`) holds a
:class:`Backend` and calls ``backend.api``; no other module knows which one is in use.

- ``libsumo`` (default): SUMO inside this process, fastest (~0.3 us per call). One simulation
  per process; cannot drive sumo-gui reliably (eclipse-sumo/sumo #13008).
- ``traci``: a ``sumo`` / ``sumo-gui`` binary (from the ``eclipse-sumo`` wheel) started as a child
  process and driven over a local socket, ~30x slower per call; used for ``--gui`` and for
  ``--traci-port PORT``, a SUMO that is already running (started with ``--remote-port PORT``,
  e.g. by another co-simulation): then the session *loads* its own options into that SUMO
  (TraCI ``load``) or, for ``attach``, takes the simulation as it is.

:class:`BackendSpec` is plain data (what the CLI builds from its flags); :func:`sumo_command`
builds and validates the full command line -- binary, options, gui options -- without starting
anything, so it can be tested without a display. Errors are :class:`BackendError`, one line.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

#: The seconds a TraCI client waits for a started SUMO to accept its connection.
CONNECT_TIMEOUT_S = 60.0
_CONNECT_POLL_S = 0.02


class BackendError(RuntimeError):
    """The backend cannot be used (no binary, no display, nothing listening on the port); the
    message is one line saying what and how to fix it."""


@dataclass(frozen=True, slots=True)
class BackendSpec:
    """How to reach SUMO.

    ``kind``: ``"libsumo"`` or ``"traci"``. ``gui``: run ``sumo-gui`` (TraCI only). ``port``:
    connect to a SUMO already listening on this port instead of starting one (TraCI only).
    ``realtime``: in the gui, one simulated second per wall second (``--delay`` = step length).
    ``binary``: the ``sumo``/``sumo-gui`` executable (default: the eclipse-sumo wheel's, then PATH).
    ``timer``: a :class:`~hgtp_sumo.sim.call_timer.CallTimer` timing every API call the session
    makes (benchmarks; None: the API's own functions, no cost).
    """

    kind: Literal["libsumo", "traci"] = "libsumo"
    gui: bool = False
    port: int | None = None
    realtime: bool = False
    binary: str | None = None
    timer: Any = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if self.kind not in ("libsumo", "traci"):
            raise BackendError(f"backend: expected 'libsumo' or 'traci', got {self.kind!r}")
        if self.kind == "libsumo" and (self.gui or self.port is not None):
            raise BackendError("backend: --gui and --traci-port need the TraCI backend (libsumo has no gui and no socket)")
        if self.port is not None and not (0 < int(self.port) < 65536):
            raise BackendError(f"--traci-port: expected a port number 1..65535, got {self.port}")
        if self.realtime and not self.gui:
            raise BackendError("--realtime: only with --gui (headless runs go as fast as they can)")

    @classmethod
    def from_flags(cls, *, gui: bool = False, traci_port: int | None = None, realtime: bool = False,
                   traci: bool = False) -> "BackendSpec":
        """The spec the command line's ``--gui``/``--traci-port``/``--realtime``/``--traci`` ask for."""
        use_traci = traci or gui or traci_port is not None
        return cls("traci" if use_traci else "libsumo", gui=gui, port=traci_port, realtime=realtime)

    @property
    def name(self) -> str:
        """``libsumo``, ``traci``, ``traci-gui`` or ``traci-port:<n>`` (for logs)."""
        if self.kind == "libsumo":
            return "libsumo"
        if self.port is not None:
            return f"traci-port:{self.port}"
        return "traci-gui" if self.gui else "traci"


LIBSUMO = BackendSpec()


def find_binary(spec: BackendSpec) -> str:
    """Path of the ``sumo`` (or ``sumo-gui``) executable for ``spec``; :class:`BackendError` if
    there is none (the eclipse-sumo wheel brings both: ``pip install eclipse-sumo==1.28.0``)."""
    name = "sumo-gui" if spec.gui else "sumo"
    if spec.binary is not None:
        path = shutil.which(spec.binary)
        if path is None:
            raise BackendError(f"SUMO binary '{spec.binary}' not found or not executable")
        return path
    try:  # the eclipse-sumo wheel's own binaries first (PATH may hold another SUMO version)
        import sumo as _wheel  # type: ignore[import-not-found]

        cand = Path(_wheel.SUMO_HOME) / "bin" / name
        if cand.is_file() and os.access(cand, os.X_OK):
            return str(cand)
    except ImportError:
        pass
    path = shutil.which(name)
    if path is None:
        raise BackendError(f"'{name}' not found: the TraCI backend needs the eclipse-sumo wheel "
                           "(pip install eclipse-sumo==1.28.0)")
    return path


def check_display(env: dict[str, str] | None = None) -> None:
    """:class:`BackendError` unless a display is available for sumo-gui (``DISPLAY`` or
    ``WAYLAND_DISPLAY`` on Linux; other systems are not checked)."""
    env = os.environ if env is None else env
    if sys.platform.startswith("linux") and not (env.get("DISPLAY") or env.get("WAYLAND_DISPLAY")):
        raise BackendError("--gui: no display (DISPLAY is not set); sumo-gui cannot open a window here")


def gui_options(spec: BackendSpec, step_s: float) -> list[str]:
    """sumo-gui options: start at once, close at the end, and with ``realtime`` a delay of one
    step length per step (``--delay`` is in ms)."""
    if not spec.gui:
        return []
    opts = ["--start", "true", "--quit-on-end", "true"]
    if spec.realtime:
        opts += ["--delay", repr(1000.0 * float(step_s))]
    return opts


def sumo_command(spec: BackendSpec, options: list[str], step_s: float, *, env: dict[str, str] | None = None) -> list[str]:
    """The full command line (binary first) that ``spec`` starts SUMO with; validates the gui's
    needs (binary, display) without starting anything. ``options`` are the session's options
    without a binary name."""
    if spec.kind == "libsumo":
        return ["sumo", *options]
    if spec.gui:
        check_display(env)
    return [find_binary(spec), *options, *gui_options(spec, step_s)]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return int(s.getsockname()[1])


class Backend:
    """One open connection to SUMO of a :class:`BackendSpec`; ``api`` is the libsumo module or
    the TraCI connection (the same functions). Not thread-safe; one per session."""

    def __init__(self, spec: BackendSpec = LIBSUMO):
        self.spec = spec
        self.api: Any = None
        self._proc: subprocess.Popen | None = None

    @property
    def is_libsumo(self) -> bool:
        return self.spec.kind == "libsumo"

    def busy(self) -> bool:
        """True when this backend cannot start now: libsumo already runs a simulation in this
        process (it holds one per process; a second ``start`` would silently close the first)."""
        if not self.is_libsumo:
            return False
        import libsumo

        return bool(libsumo.isLoaded())

    def start(self, options: list[str], step_s: float, *, stderr_path: Path | None = None) -> None:
        """Start SUMO with ``options`` (or, with ``spec.port``, connect and load them into the
        running SUMO). ``stderr_path`` receives the child's stderr (TraCI)."""
        self._start(options, step_s, stderr_path)
        if self.spec.timer is not None:
            self.api = self.spec.timer.proxy(self.api)

    def _start(self, options: list[str], step_s: float, stderr_path: Path | None) -> None:
        if self.is_libsumo:
            import libsumo

            libsumo.start(sumo_command(self.spec, options, step_s))
            self.api = libsumo
            return
        if self.spec.port is not None:
            self.api = self._connect(int(self.spec.port), None)
            self.api.load(list(options))
            return
        cmd = sumo_command(self.spec, options, step_s)
        port = _free_port()
        err = open(stderr_path, "wb") if stderr_path is not None else subprocess.DEVNULL
        try:
            self._proc = subprocess.Popen([*cmd, "--remote-port", str(port)], stdout=subprocess.DEVNULL, stderr=err)
        finally:
            if stderr_path is not None:
                err.close()
        self.api = self._connect(port, self._proc)

    def attach(self) -> None:
        """Connect to the SUMO listening on ``spec.port`` and take its simulation as it is
        (``hgtp-sumo attach --traci-port``)."""
        if self.spec.port is None:
            raise BackendError("attach to a running SUMO needs --traci-port")
        self.api = self._connect(int(self.spec.port), None)

    @staticmethod
    def _connect(port: int, proc: subprocess.Popen | None):
        """A TraCI connection to localhost:``port``, polled every 20 ms (traci's own retry loop
        sleeps whole seconds and prints), until ``proc`` exits or the timeout."""
        from traci.connection import Connection

        deadline = time.monotonic() + (CONNECT_TIMEOUT_S if proc is not None else 2.0)
        while True:
            try:
                return Connection("localhost", port, proc, None, True, None)
            except OSError:
                if proc is not None and proc.poll() is not None:
                    import traci.exceptions

                    raise traci.exceptions.FatalTraCIError("Process Error: SUMO exited before accepting the connection") from None
                if time.monotonic() > deadline:
                    if proc is None:
                        raise BackendError(f"--traci-port {port}: nothing is listening there "
                                           f"(start SUMO with --remote-port {port})") from None
                    proc.kill()
                    raise BackendError(f"SUMO did not accept a TraCI connection within {CONNECT_TIMEOUT_S:g} s") from None
                time.sleep(_CONNECT_POLL_S)

    def raw(self, domain: str, name: str):
        """The per-step function ``domain.name``: for libsumo the SWIG function behind the
        wrapper (saves one Python call, ~0.15 us), else the connection's method."""
        fn = self._raw(domain, name)
        return fn if self.spec.timer is None else self.spec.timer.wrap(fn, step=(domain, name) == ("simulation", "step"))

    def _raw(self, domain: str, name: str):
        api = self.api if self.spec.timer is None else self.api._target
        public = getattr(getattr(api, domain), name)
        if not self.is_libsumo:
            return public
        module = getattr(getattr(api, "libsumo", None), "_libsumo", None)
        return getattr(module, f"{domain}_{name}", public) if module is not None else public

    def close(self) -> None:
        """Close the simulation (SUMO writes its outputs); idempotent. libsumo: then clear the
        moves it would hand the next simulation of this process (:mod:`hgtp_sumo.sim.leftovers`),
        also when the simulation was already closed underneath."""
        api, self.api = self.api, None
        if api is None:
            return
        try:
            api.close()
        finally:
            if self.is_libsumo:
                from .leftovers import clear_remote_control

                clear_remote_control()
            if self._proc is not None:
                try:
                    self._proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    self._proc.kill()
                self._proc = None

"""Faults on the controller's and attach's paths: an ego that vanishes mid-run ends the takeover
as a *failure* (not a handback at the route's end), a driver error hands the ego back to SUMO
before it propagates, and what cannot be measured is refused before anything runs."""

from __future__ import annotations

import pytest

from hgtp_sumo.bench.traffic_cfg import write_traffic_sumocfg
from hgtp_sumo.config.base import ConfigError


@pytest.fixture
def user_sim(tmp_path):
    """The user's own libsumo simulation (a flow on the S-bend, the ego departing at 1 s) and a
    tactical Controller for its ego."""
    import libsumo

    from hgtp_sumo import Controller

    cfg = write_traffic_sumocfg(tmp_path / "user", vehs_per_hour=600.0, ego_depart_s=1.0, end_s=40.0, ego_route="c3a c3b c3c c3d")
    ctl = Controller.from_config({"driver": {"type": "tactical"}}, ego_id="ego")
    libsumo.start(["sumo", "-c", str(cfg), "--no-step-log", "true"])
    try:
        yield libsumo, ctl
    finally:
        libsumo.close()


def _drive(sumo, ctl, tenth):
    """The user's loop: one controller step, one simulation step; after the controller's 10th
    active step ``tenth()`` steps the simulation instead (and meddles). Returns (steps, active)."""
    outs, active = [], 0
    for _ in range(300):
        out = ctl.step(sumo)
        outs.append(out)
        if out.done:
            break
        active += out.active
        if out.active and active == 10:
            tenth()
        else:
            sumo.simulationStep()
    return outs, active


def test_an_ego_removed_mid_run_is_a_failure_not_a_handback(user_sim):
    sumo, ctl = user_sim

    def remove():
        sumo.simulationStep()
        sumo.vehicle.remove("ego")  # by another client, between two of our steps
        try:
            sumo.simulationStep()
        except sumo.TraCIException:  # SUMO 1.28 names the ego's context subscription
            pass

    outs, active = _drive(sumo, ctl, remove)
    last = outs[-1]
    assert active == 10 and last.done and last.fault == "vanished", last
    assert "could not be observed" in last.reason
    assert not any(o.failed for o in outs[:-1])


def test_an_ego_sumo_did_not_put_where_commanded_is_a_failure(user_sim):
    sumo, ctl = user_sim

    def override():  # another client overrides our command for this step
        sumo.vehicle.setSpeed("ego", 5.0)
        sumo.simulationStep()

    outs, active = _drive(sumo, ctl, override)
    last = outs[-1]
    assert active == 10 and last.done and last.fault == "command_not_honoured", last
    assert "SUMO did not put 'ego' where it was commanded" in last.reason
    assert sumo.vehicle.getSpeedMode("ego") == 31  # handed back to SUMO


def test_a_driver_error_hands_the_ego_back_before_it_propagates(user_sim):
    sumo, ctl = user_sim
    for _ in range(100):
        if ctl.step(sumo).active:
            break
        sumo.simulationStep()
    assert sumo.vehicle.getSpeedMode("ego") == 0  # ours while we drive it
    sumo.simulationStep()

    def act(obs):
        raise RuntimeError("driver bug")

    ctl.policy.act = act
    with pytest.raises(RuntimeError, match="driver bug"):
        ctl.step(sumo)
    assert sumo.vehicle.getSpeedMode("ego") == 31  # SUMO's driver has it back
    assert ctl.step(sumo).done  # and the controller will not drive it again


def test_ssm_with_an_ego_vtype_is_refused(tmp_path):
    from hgtp_sumo.takeover.attach import plan_attach
    from hgtp_sumo.config.controller import ControllerConfig

    cfg = write_traffic_sumocfg(tmp_path / "user", vehs_per_hour=600.0, ego_depart_s=1.0, end_s=40.0, ego_route="c3a c3b c3c c3d")
    ctl = ControllerConfig.model_validate({"outputs": {"ssm": True}})
    with pytest.raises(ConfigError, match=r"outputs\.ssm: the SSM output needs the ego's id"):
        plan_attach(cfg, ctl, ego_type="av")
    plan_attach(cfg, ctl, ego_id="ego")  # by id it is fine

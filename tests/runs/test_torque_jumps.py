"""A load that jumps where no breakpoint says so (a plain function of time): the torque
splines end on either side of the jump instead of ringing across it, the jump is reported
(``meta["diagnostics"]["tau_jumps"]``, one warning line), and the same load as a
:class:`~spacerobot.Step` profile (breakpoint known) raises no such line."""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest

import spacerobot as sr
from spacerobot.integrate.stepping import Nodes
from spacerobot.runs import pipeline

pytestmark = pytest.mark.xdist_group("torque-jumps")  # one worker: the module's runs once

T_JUMP = 1.3


def _scenario(force) -> sr.Scenario:
    base = sr.load_scenario("paper-2").with_options(dt=0.01)
    load = base.loads[0]
    return replace(base, loads=[replace(load, force=force)] + list(base.loads[1:]))


F0 = np.asarray(sr.load_scenario("paper-2").loads[0].force, dtype=float)  # [N]


def _jumping(t: float) -> np.ndarray:
    return F0 * (1.0 if t < T_JUMP else 2.0)


def _run(scenario: sr.Scenario) -> tuple[sr.Result, list[str]]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = sr.run(scenario)
    return result, [str(w.message) for w in caught]


@pytest.fixture(scope="module")
def jumped() -> tuple[sr.Result, list[str]]:
    return _run(_scenario(_jumping))


def test_the_jump_is_found_and_reported_once(jumped) -> None:
    result, lines = jumped
    jumps = result.meta["diagnostics"]["tau_jumps"]
    assert len(jumps) == 1
    (t0, t1), joint = jumps[0]["t"], jumps[0]["joint"]
    assert t0 < T_JUMP <= t1 and t1 - t0 < 1e-5  # the tiny step the step control made
    lines = [line for line in lines if "jump" in line]
    assert len(lines) == 1
    assert (f"the torques jump by {jumps[0]['change']:.3g} N·m ({joint}) at t = "
            f"{0.5 * (t0 + t1):.6g} s") in lines[0]
    assert "where no breakpoint is known" in lines[0] and "Step or Pulse" in lines[0]


def test_the_torque_spline_does_not_ring_across_the_jump() -> None:
    setup = pipeline.prepare(_scenario(_jumping))
    plan = setup.planner.plan(setup.q0, setup.scenario.initial.momentum,
                              setup.scenario.duration, setup.scenario.dt, tol=setup.plan_tol,
                              max_step=setup.scenario.internal_max_step)
    nodes = plan.nodes
    tau_n, _ = sr.plan_torques(setup.robot, setup.loads, nodes.t_eval, nodes.q, nodes.v,
                               plan.node_a)
    jumps = nodes.jumps(tau_n)
    assert len(jumps) == 1 and nodes.t[jumps[0]] < T_JUMP <= nodes.t[jumps[0] + 1]
    for spline, name in ((nodes.spline(tau_n), "split"),
                         (nodes.spline(tau_n, jumps=[]), "one spline")):
        # between the nodes 0.01 s either side: within the range of the node values
        near = (nodes.t > T_JUMP - 0.01) & (nodes.t < T_JUMP + 0.01)
        low, high = tau_n[near].min(axis=0), tau_n[near].max(axis=0)
        times = np.linspace(T_JUMP - 0.005, T_JUMP + 0.005, 2001)
        values = np.array([spline.at(t) for t in times])
        over = np.maximum(values - high, low - values).max()
        jump = np.abs(tau_n[jumps[0] + 1] - tau_n[jumps[0]]).max()
        if name == "split":
            assert over <= 1e-6 * jump
        else:  # what the split avoids: an overshoot of the order of the jump
            assert over > 0.1 * jump


def test_the_replay_after_the_jump_is_close_to_the_tolerance(jumped) -> None:
    result, _ = jumped
    acc = result.meta["accuracy"]
    # one spline across the jump missed by 2.4e5x the tolerance (at dt = 1 ms); split,
    # what is left is the tiny step's share of the jump (the jump's time within that step)
    assert acc["replay_error"] < 10 * acc["tolerance"]


def test_the_same_load_as_a_step_profile_has_no_jump_line() -> None:
    result, lines = _run(_scenario(sr.Step(2.0 * F0, T_JUMP, before=F0)))
    assert result.meta["diagnostics"]["tau_jumps"] == []
    assert not [line for line in lines if "jump" in line]
    assert result.meta["accuracy"]["status"] == "met"


def _nodes(t: np.ndarray) -> Nodes:
    m = len(t)
    step = np.ones(m, dtype=bool)
    step[-1] = False
    z = np.zeros((m, 1))
    return Nodes(t=t, t_eval=t, q=z, v=z, y=z, f=z, sigma=z, k_end=z, step=step,
                 evaluations=0, rejected=0)


def test_jumps_on_made_up_nodes() -> None:
    # steps shrinking towards a jump at 0.5 and growing after it, as the step control does
    gaps = 0.1 * 0.5 ** np.arange(20)
    t = np.concatenate([[0.0], 0.5 - gaps, 0.5 + gaps[::-1], [1.0]])
    smooth = np.column_stack([np.sin(3 * t), 1e-3 * np.cos(t), np.full_like(t, 2.0)])
    nodes = _nodes(t)
    assert nodes.jumps(smooth) == []
    # constant plus rounding: not a jump
    noisy = smooth.copy()
    noisy[:, 2] += 1e-16 * np.random.default_rng(0).standard_normal(len(t))
    assert nodes.jumps(noisy) == []
    stepped = smooth.copy()
    stepped[t > 0.5, 0] += 0.1
    i = int(np.flatnonzero(t > 0.5)[0]) - 1
    assert nodes.jumps(stepped) == [i]
    # a kink (a jump in the slope) is not a jump
    kinked = smooth.copy()
    kinked[:, 0] += 5.0 * np.maximum(t - 0.5, 0.0)
    assert nodes.jumps(kinked) == []

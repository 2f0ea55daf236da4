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




def test_a_turning_point_next_to_a_segment_end_is_not_a_jump() -> None:
    """Seen on dual-panda's first 2 s (posture, no loads): a joint torque turned just
    before the trajectory's breakpoint t = 1 s (its change in the step before was 1.4e-9
    N·m, in the segment's last step 4.9e-6 N·m); with one neighbour there, that step was
    taken for a jump (and no refinement followed: accuracy exceeded 52x). A neighbour's
    slope counts as at least the column's range over the duration. (The nodes and changes
    around t = 1 s are the measured ones.)"""
    t = np.array([0.0, 0.3, 0.6, 0.8, 0.9, 0.95471106, 0.97013317, 0.98506658, 1.0, 1.0,
                  1.02, 1.5, 2.0])
    nodes = _nodes(t)
    nodes.step[8] = False  # the segment [0, 1] ends at node 8; node 9 starts [1, 2]
    torque = np.array([0.0349, 0.0348, 0.03465, 0.03461, 0.034600, 0.03459825, 0.03459363,
                       0.0, 0.0, 0.0, 0.0346, 0.0347, 0.0349])
    torque[7] = torque[6] - 1.366e-9  # the measured changes [N·m]
    torque[8] = torque[9] = torque[7] + 4.862e-6
    assert nodes.jumps(torque[:, None]) == []
    # the same change in a step of 1e-6 s is a jump
    t_jump = t.copy()
    t_jump[7] = 1.0 - 1e-6
    jumpy = _nodes(t_jump)
    jumpy.step[8] = False
    assert jumpy.jumps(torque[:, None]) == [7]

"""Bounded work: the limits of a run and the likely cause when one is crossed.

A run's integration (plan and replay, each) may take at most ``max_steps`` internal and
rejected steps, must keep a pace that finishes within them (checked after
:data:`PACE_AFTER` steps), and may have a wall-time limit
(``timeout`` [s]). Crossing one stops the run with a :class:`~spacerobot.errors.WorkLimitError`
whose message ends with the likely cause (:func:`likely_cause`): a singularity (the
condition number is high), a fast load (a load's period against the steps), or rates that
grow (a load too large).

The read-time floors (:func:`check_tolerance`, :func:`check_max_step`,
:func:`check_frequency`) refuse settings no integration can meet before anything runs.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

#: Steps a run takes before its pace is checked (see ``stepping.over_pace``).
PACE_AFTER = 500

#: Default largest number of internal and rejected steps of a plan or a replay. The
#: shipped scenarios take at most 481 (plan) and 402 (replay) at the default tolerance.
DEFAULT_MAX_STEPS = 100_000
#: Smallest tolerance [m]. Positions of a robot of ~1 m are rounded at 2.2e-16 m per
#: operation and a run sums thousands of steps: paper-3 meets 1e-13 m (27 655 plan steps,
#: replay error 9.9e-14 m) but not 1e-14 m (59 519 plan steps, and still a plan deviation
#: of 2e-13 m and a replay error of 9.1e-14 m: rounding), so below 1e-13 m the error
#: estimates are rounding noise and the steps shrink without end.
MIN_TOLERANCE = 1e-13
#: Fewest steps per period of a sine load the integration needs (RK4 on a sine).
STEPS_PER_PERIOD = 8


@dataclass(frozen=True)
class WorkLimits:
    """The limits of one run's work.

    Attributes:
        max_steps: Largest number of internal and rejected steps per integration.
        timeout: Wall-time limit of the run [s] (``None``: none).
    """

    max_steps: int = DEFAULT_MAX_STEPS
    timeout: float | None = None

    def deadline(self, runs: int = 1) -> float | None:
        """``time.monotonic()`` [s] at which ``runs`` runs advanced together stop.

        Runs advanced together share one budget: ``timeout`` times their number.
        """
        if self.timeout is None:
            return None
        return time.monotonic() + self.timeout * max(1, runs)


def check_tolerance(tolerance: float, where: str) -> None:
    """Refuse a tolerance below :data:`MIN_TOLERANCE` (``where``: the key, for the message).

    Raises:
        ValueError: With a one-line reason (the caller names the file).
    """
    if tolerance < MIN_TOLERANCE:
        raise ValueError(f"{where}: {tolerance:g} m is below the floor of {MIN_TOLERANCE:g} m "
                         "(rounding of the positions; no integration can keep it)")


def check_max_step(max_step: float, duration: float, max_steps: int, where: str) -> None:
    """Refuse a ``max_step`` [s] so small that the duration needs more than ``max_steps``.

    Raises:
        ValueError: With a one-line reason naming the floor ``duration / max_steps``.
    """
    floor = duration / max_steps
    if max_step < floor:
        raise ValueError(f"{where}: {max_step:g} s makes at least {duration / max_step:.3g} "
                         f"steps over the {duration:g} s, more than max_steps = {max_steps}; "
                         f"the floor is duration / max_steps = {floor:.3g} s")


def check_frequency(frequency: float, duration: float, max_steps: int, where: str) -> None:
    """Refuse a sine frequency [Hz] whose periods cannot be resolved within ``max_steps``.

    Raises:
        ValueError: With a one-line reason (periods in the run, the steps they need).
    """
    need = frequency * duration * STEPS_PER_PERIOD
    if need > max_steps:
        raise ValueError(
            f"{where}: {frequency:g} Hz makes {frequency * duration:.3g} periods in the "
            f"{duration:g} s run; at {STEPS_PER_PERIOD} steps per period that is "
            f"{need:.3g} steps, more than max_steps = {max_steps} (the largest frequency "
            f"is {max_steps / (STEPS_PER_PERIOD * duration):.3g} Hz)")


def load_frequencies(loads: Sequence[Any]) -> list[tuple[str, float]]:
    """``(label, frequency [Hz])`` of every periodic load profile (a ``frequency`` attribute)."""
    out = []
    for k, load in enumerate(loads):
        for key in ("force", "moment"):
            f = getattr(getattr(load, key), "frequency", None)
            if isinstance(f, (int, float)) and f > 0:
                name = f" '{load.name}'" if getattr(load, "name", "") else ""
                out.append((f"loads[{k}]{name} {key}", float(f)))
    return out


def likely_cause(error: Any, loads: Sequence[Any], condition: float | None = None,
                 warn_condition: float = 1e3, task: str | None = None,
                 load_size: tuple[float, float] | None = None,
                 feedback: tuple[str, float, float, float, float] | None = None) -> str:
    """The likely cause of a crossed limit (``error``: a :class:`WorkLimitError`).

    Args:
        error: The error (its ``step`` [s] is the last step size tried).
        loads: The run's loads (:class:`~spacerobot.motion.loads.Load`).
        condition: Largest condition number of the task Jacobian so far (plan only).
        warn_condition: Above it, a singularity is the likely cause.
        task: The end-effector closest to singular.
        load_size: The largest force [N] and moment [N·m] at the time it stopped.
        feedback: Of a replay with feedback at a rate that grew (:func:`growing_feedback`):
            the controller, the largest feedback of the first half of the ticks and of the
            last tick [N·m or N], the last tick [s] and the rate [Hz].
    """
    pace = (f"at its pace about {error.projected:.3g} steps in all"
            if math.isfinite(error.projected) else f"{error.steps} steps done")
    if error.kind == "timeout" and (error.steps < PACE_AFTER or (
            error.max_steps is not None and error.projected <= error.max_steps)):
        return f"the run is slow, not stuck ({pace}): give it more time"
    if condition is not None and condition >= warn_condition:
        near = f" (end-effector '{task}')" if task else ""
        return f"likely a singularity: condition number {condition:.3g}{near}"
    step = float(error.step) if math.isfinite(error.step) else 0.0
    fast = [(label, f) for label, f in load_frequencies(loads) if f * step >= 1e-3]
    if fast:
        label, f = max(fast, key=lambda x: x[1])
        return (f"likely a fast load: {label} is a sine of {f:g} Hz (period {1 / f:.3g} s) "
                f"against steps of {step:.3g} s")
    if error.kind == "max_steps" and error.max_steps is not None \
            and error.projected <= 10 * error.max_steps:
        return f"the run needs more steps, it is not stuck ({pace}): raise max_steps"
    if feedback is not None:
        kind, first, last, tick, rate = feedback
        return (f"likely an unstable feedback: the {kind} feedback held at the ticks grew "
                f"from {first:.3g} to {last:.3g} (N·m; N on prismatic joints) by t = "
                f"{tick:.6g} s, a sampled feedback too stiff for its rate: lower kp and kd, "
                f"or raise rate_hz ({rate:g} Hz)")
    size = ""
    if load_size is not None:
        size = f" (largest load {load_size[0]:.3g} N, {load_size[1]:.3g} N·m)"
    return f"likely a load too large: the rates grow and the steps shrink{size}"


def growing_feedback(kind: str, ticks: Sequence[float], held: Sequence[Any],
                     rate: float | None) -> tuple[str, float, float, float, float] | None:
    """``likely_cause``'s ``feedback`` if the held feedback grew, else ``None``.

    Grown: the largest |feedback| at the last tick is more than twice the largest of the
    first half of the ticks (at least 4 ticks). With exact gains a sampled PD whose rate is
    too low for them grows geometrically from tick to tick.
    """
    if rate is None or len(held) < 4:
        return None
    sizes = [max((abs(x) for x in h.tolist()), default=0.0) for h in held]
    first, last = max(sizes[:len(sizes) // 2]), sizes[-1]
    if not (last > 2.0 * first):  # (NaN: not grown)
        return None
    return kind, first, last, float(ticks[-1]), float(rate)


def load_size(loads: Any, t: float) -> tuple[float, float] | None:
    """Largest force [N] and moment [N·m] of a load set at ``t`` [s] (``None`` if unknown)."""
    if not len(loads):
        return None
    try:
        forces, moments = loads._forces_moments(t)
        return (float(max(math.hypot(*f) for f in forces)),
                float(max(math.hypot(*m) for m in moments)))
    except Exception:  # (a user's function that fails there: no figure)
        return None


#: Largest estimated memory of one run's output arrays and their intermediates [B]
#: (and at most half of the memory available when the run starts).
MAX_OUTPUT_BYTES = 1_000_000_000


def output_bytes(samples: int, nq: int, nv: int, nj: int, frames: int) -> int:
    """Estimated peak memory [B] of a run's arrays on its output grid.

    The result's arrays per sample (``q``, ``v``, ``a``, ``tau``, three end-effector
    arrays, the replay's ``q``, ``v`` and momentum, momentum, wrench, residual, ...) twice
    (the plan's and the replay's intermediates), plus 13 × nv (the momentum maps of the
    dense output). Measured peaks per sample: paper-3 (nv = 10) 1 958 B at 50 001 samples
    (estimate 2 656, result arrays 808); tri-arm (nv = 24) 5 431 B at 40 001 (estimate
    5 616, result arrays 1 560).
    """
    result = 2 * nq + 3 * nv + nj + 9 * frames + frames + 6 * 4 + 1
    return 8 * samples * (2 * result + 13 * nv)


def available_memory() -> int | None:
    """Memory available to a new allocation [B] (Linux ``MemAvailable``), or ``None``."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def check_output_size(samples: int, nq: int, nv: int, nj: int, frames: int,
                      where: str) -> None:
    """Refuse a run whose output would need more than the memory limit, before allocating.

    The limit is :data:`MAX_OUTPUT_BYTES`, or half of :func:`available_memory` if smaller.

    Raises:
        ValueError: ``WHERE: N samples need about X GB ...`` (one line, with the limit).
    """
    need = output_bytes(samples, nq, nv, nj, frames)
    limit, why = MAX_OUTPUT_BYTES, "the limit of spacerobot.integrate.limits.MAX_OUTPUT_BYTES"
    free = available_memory()
    if free is not None and free // 2 < limit:
        limit, why = free // 2, f"half of the {free / 1e9:.3g} GB of memory available"
    if need > limit:
        raise ValueError(f"{where}: {samples} output samples need about {need / 1e9:.3g} GB "
                         f"(estimate), more than {limit / 1e9:.3g} GB ({why}); choose a "
                         "larger dt or a shorter duration")

"""Exceptions of spacerobot, all rooted in :class:`SpaceRobotError`.

Every message is one line that says what is wrong, where (file, key, frame, time), and,
where there is a finite set of valid choices, lists them.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable


class SpaceRobotError(Exception):
    """Base class of every error raised by spacerobot on bad input or a failed plan."""


#: Characters that end a line (for ``str.splitlines`` or a terminal) or hide text: control
#: characters but the tab, and the Unicode line and paragraph separators.
_BREAKS = re.compile("[\x00-\x08\x0a-\x1f\x7f-\x9f\u2028\u2029]")


def one_line(text: str) -> str:
    r"""``text`` with each character that would break or hide its line escaped (``\\n``)."""
    return _BREAKS.sub(lambda m: m.group().encode("unicode_escape").decode("ascii"), text)


def printable(exc: BaseException) -> str:
    """The message of ``exc`` as printed: one line, or its header and one line per problem.

    A message lists several problems (``exc.problems``, one line each) or is one line;
    what an input put in it (a name with a newline or a control character) is escaped.
    """
    text = str(exc)
    problems = getattr(exc, "problems", None)
    if problems and len(problems) > 1:
        tail = "".join(f"\n  {line}" for line in problems)
        if text.endswith(tail):
            return "\n".join([one_line(text[: -len(tail)])]
                             + [f"  {one_line(line)}" for line in problems])
    return one_line(text)


def _choices(values: Iterable[str], limit: int = 30) -> str:
    values = list(values)
    shown = ", ".join(values[:limit])
    if len(values) > limit:
        shown += f", ... ({len(values) - limit} more)"
    return shown or "(none)"


class SpaceRobotWarning(UserWarning):
    """What spacerobot assumed about a robot or an input to go on (one line each)."""


class ModelError(SpaceRobotError):
    """A robot description cannot be loaded or is not usable as a free-floating robot."""


class FrameNotFound(SpaceRobotError):
    """A frame name is not in the model.

    Attributes:
        name: The name asked for.
        frames: The frame names the model has.
    """

    def __init__(self, name: str, frames: Iterable[str], where: str = "") -> None:
        self.name = name
        self.frames = list(frames)
        prefix = f"{where}: " if where else ""
        close = closest_names(name, self.frames)
        hint = f"closest: {', '.join(close)}" if close else "no close name"
        super().__init__(
            f"{prefix}frame '{name}' is not in the model; {hint}; {len(self.frames)} frames "
            "(spacerobot info URDF lists them)"
        )


def closest_names(name: str, names: Iterable[str], limit: int = 5) -> list[str]:
    """Up to ``limit`` of ``names`` closest to ``name``, closest first.

    :func:`difflib.get_close_matches` (case-insensitive), then the names that contain
    ``name`` or that it contains (``'sat'`` finds ``'satellite'``), shortest first.
    """
    import difflib

    unique = list(dict.fromkeys(names))
    lower: dict[str, list[str]] = {}
    for n in unique:
        lower.setdefault(n.lower(), []).append(n)
    key = name.lower()
    found = [n for match in difflib.get_close_matches(key, list(lower), n=limit, cutoff=0.6)
             for n in lower[match]]
    if key:
        found += sorted((n for n in unique if key in n.lower() or n.lower() in key),
                        key=lambda n: abs(len(n) - len(name)))
    return list(dict.fromkeys(found))[:limit]


class ScenarioError(SpaceRobotError):
    """A scenario (TOML file or Python arguments) is invalid."""


class UnknownScenario(ScenarioError):
    """A scenario name is neither a built-in scenario nor an existing file."""

    def __init__(self, name: str, builtins: Iterable[str]) -> None:
        self.name = name
        self.builtins = list(builtins)
        super().__init__(
            f"scenario '{name}' is neither a built-in scenario nor a TOML file; "
            f"built-in: {_choices(self.builtins)}"
        )


class InverseKinematicsError(SpaceRobotError):
    """The initial configuration cannot reach the end-effector start points."""


class SingularityError(SpaceRobotError):
    """The task equations are singular (or nearly so) at some instant of the plan.

    Raised when the condition number of the generalized task Jacobian exceeds its limit, or
    when the plan has drifted off the reference (``drift``): that is what happens when a
    task crosses a singularity (e.g. leaves the workspace) between two samples, where the
    sampled condition number stays moderate.

    Attributes:
        time: Time of the failure [s].
        condition: Condition number of the generalized task Jacobian (with ``drift``: the
            largest one sampled so far).
        task: Name of the end-effector frame whose rows are closest to singular (with
            ``drift``: the one furthest off its reference).
        arm: Name of the arm that carries it.
        drift: Distance [m] / angle [rad] of the plan from the reference, or ``None``.
        step: With an error-controlled plan: the step size [s] the integration fell to.
    """

    def __init__(self, time: float, condition: float, task: str, arm: str, limit: float,
                 drift: float | None = None, dt: float | None = None,
                 step: float | None = None) -> None:
        self.time = time
        self.condition = condition
        self.task = task
        self.arm = arm
        self.drift = drift
        if step is not None:  # the error-controlled integration could not go on
            detail = (f"the joint rates grow without bound (the integration step fell to "
                      f"{step:.3g} s; largest condition number so far {condition:.3e}): "
                      "the task passes through a singularity or leaves the workspace")
        elif drift is None:
            detail = f"condition number {condition:.3e} exceeds {limit:.1e}"
        else:
            coarse = f" or dt = {dt:g} s is too coarse" if dt is not None else ""
            detail = (f"the plan is {drift:.3g} m/rad off the reference (limit {limit:.1e}; "
                      f"largest condition number so far {condition:.3e}): the task passes "
                      f"through a singularity or leaves the workspace{coarse}")
        super().__init__(
            f"task singular at t = {time:.4f} s: {detail}; closest to singular: "
            f"end-effector '{task}' (arm '{arm}')"
        )


class CompareError(SpaceRobotError):
    """A momentum mode of a comparison failed (:func:`spacerobot.compare`).

    The message names the failing mode(s): ``momentum ignored: <message of the error>``.

    Attributes:
        mode: The failing mode (``"ignored"`` or ``"considered"``), or both joined by
            ``" and "``.
        failures: The error of each failing mode, by mode.
        results: The results of the modes that succeeded, by mode (maybe empty).
        cause: The error of the first failing mode.
    """

    def __init__(self, failures: dict[str, SpaceRobotError],
                 results: dict[str, object] | None = None) -> None:
        self.failures = dict(failures)
        self.results = dict(results or {})
        self.mode = " and ".join(self.failures)
        self.cause = next(iter(self.failures.values()))
        super().__init__("; ".join(f"momentum {mode}: {exc}"
                                   for mode, exc in self.failures.items()))


class AccuracyError(SpaceRobotError):
    """A run missed its tolerance and the scenario asks for ``strict_accuracy``."""


class JointLimitError(SpaceRobotError):
    """A planned motion leaves the joint position limits of the URDF."""


class NonFiniteError(SpaceRobotError):
    """A computation produced NaN or infinity."""


class StepSizeError(SpaceRobotError):
    """The error-controlled integration cannot reach its tolerance (step size collapsed).

    Attributes:
        time: Time of the last accepted node [s].
        step: The step size it fell to [s].
    """

    def __init__(self, message: str, time: float, step: float) -> None:
        self.time = time
        self.step = step
        super().__init__(message)


class WorkLimitError(SpaceRobotError):
    """A run crossed a limit of its work: ``max_steps``, the step pace, or its wall time.

    Attributes:
        kind: ``"max_steps"`` (internal and rejected steps), ``"pace"`` (the steps so far
            would need more than ``max_steps`` for the duration) or ``"timeout"``.
        time: Time the integration had reached [s].
        steps: Internal and rejected steps taken so far.
        step: The last step size tried [s].
        projected: Steps the whole duration would take at the pace so far.
        max_steps: The limit of steps (``None``: none).
    """

    def __init__(self, message: str, kind: str, time: float, steps: int, step: float,
                 projected: float = math.inf, max_steps: int | None = None) -> None:
        self.kind = kind
        self.time = time
        self.steps = steps
        self.step = step
        self.projected = projected
        self.max_steps = max_steps
        super().__init__(message)

    def with_cause(self, cause: str) -> WorkLimitError:
        """The same error with ``: cause`` appended to its message."""
        return WorkLimitError(f"{self}: {cause}", self.kind, self.time, self.steps, self.step,
                              self.projected, self.max_steps)


class UserFunctionError(ScenarioError):
    """A user's function (a trajectory or load function) raised, exited or hung.

    Attributes:
        function: Its name.
        time: The time it was called at [s].
    """

    def __init__(self, message: str, function: str, time: float) -> None:
        self.function = function
        self.time = time
        super().__init__(message)


class OutputError(SpaceRobotError):
    """An output file or folder cannot be written (a file in the way, a read-only folder).

    The default error of :mod:`spacerobot.runs.atomic`; the library functions that write files
    raise their own class instead (:class:`ResultError`, :class:`PlotError`, ...).
    """


class ResultError(SpaceRobotError):
    """A result file is missing, incomplete or not a spacerobot result."""


class MountError(SpaceRobotError):
    """Arms cannot be mounted as asked (``spacerobot mount``)."""


class UnknownArm(MountError):
    """An arm name is not one example-robot-data ships (and not a file).

    Attributes:
        name: The name asked for.
        arms: The arm names available.
    """

    def __init__(self, name: str, arms: Iterable[str]) -> None:
        self.name = name
        self.arms = list(arms)
        super().__init__(
            f"arm '{name}' is neither an example-robot-data arm nor a URDF file; "
            f"available arms: {_choices(self.arms, limit=100)}"
        )


class ViewerError(SpaceRobotError):
    """A result cannot be shown (bad option, HTML target, meshcat server failure)."""


class PlotError(SpaceRobotError):
    """Figures cannot be made or written (bad format, unwritable folder, no matplotlib)."""


class StudyError(SpaceRobotError):
    """A study file (batch sweep over scenarios) is invalid."""


class BatchError(SpaceRobotError):
    """A batch study cannot be carried out (output folder, executor, records)."""

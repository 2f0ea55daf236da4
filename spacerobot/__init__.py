"""spacerobot: motion planning of free-floating space robots with nonconserved momenta.

The linear and angular momenta of a satellite carrying arms are not conserved when external
forces and moments act on the satellite and on the end-effectors; the planner accounts for
that change so that the arm torques alone track the end-effector references.

Quick start::

    import spacerobot as sr
    result = sr.run("paper-3")               # the paper's Situation 3, momentum considered
    result.save("out/paper-3")               # out/paper-3/result.npz
    print(result.summary()["ee_error_mm"])   # replayed tracking error per end-effector [mm]
"""

from ._version import __version__
from .errors import (
    AccuracyError,
    BatchError,
    CompareError,
    FrameNotFound,
    InverseKinematicsError,
    JointLimitError,
    ModelError,
    MountError,
    NonFiniteError,
    OutputError,
    PlotError,
    ResultError,
    ScenarioError,
    SingularityError,
    SpaceRobotError,
    SpaceRobotWarning,
    StudyError,
    UnknownArm,
    UnknownScenario,
    UserFunctionError,
    ViewerError,
    WorkLimitError,
)

# The rest is imported on first use (PEP 562): ``import spacerobot`` stays quick (no
# Pinocchio, SciPy, yourdfpy, meshcat or matplotlib) and each name pulls in only its module.
# public name -> (module under spacerobot, name in it). No public name is the name of a
# top-level subpackage, so importing a module never rebinds one: ``spacerobot.mount`` stays
# the function (the module is ``spacerobot.model.mount``).
_LAZY: dict[str, tuple[str, str]] = {
    **{n: ("runs.batch", n) for n in ("BatchReport", "run_chunk", "run_study")},
    **{n: ("physics.dynamics", n) for n in ("plan_torques", "replay")},
    **{n: ("motion.loads", n) for n in ("Load", "LoadSet")},
    "system_momentum": ("physics.momentum", "momentum"),
    "momentum_matrix": ("physics.momentum", "momentum_matrix"),
    **{n: ("model.mount", n) for n in ("ArmMount", "BoxSatellite", "MountReport",
                                       "available_arms", "mount")},
    **{n: ("runs.pipeline", n) for n in ("compare", "run", "run_many")},
    **{n: ("planning.planner", n) for n in ("Plan", "Planner")},
    "write_plots": ("viz.plots", "write_plots"),
    **{n: ("motion.profiles", n) for n in ("Pulse", "Ramp", "Sine", "Step", "Table")},
    "Posture": ("planning.redundancy", "Posture"),
    "Result": ("runs.results", "Result"),
    **{n: ("model.robot", n) for n in ("Robot", "RobotOptions", "RobotState", "load_robot")},
    **{n: ("inputs.scenario", n) for n in ("InitialState", "Scenario", "builtin_scenarios",
                                           "load_scenario")},
    **{n: ("runs.study", n) for n in ("Study", "load_study", "study_from_dict")},
    **{n: ("viz.studyplot", n) for n in ("plot_distribution", "plot_study")},
    "register_metric": ("runs.metrics", "register_metric"),
    **{n: ("inputs.tables", n) for n in ("TableModel", "register_profile",
                                         "register_trajectory")},
    "EndEffectorTask": ("motion.tasks", "EndEffectorTask"),
    **{n: ("motion.trajectories", n) for n in ("FunctionTrajectory", "Hold", "Line",
                                               "Spline", "Trajectory")},
    **{n: ("viz.viewer", n) for n in ("LiveViewer", "write_html")},
}


def __getattr__(name: str) -> object:
    from importlib import import_module

    if name not in _LAZY:  # a subpackage, e.g. ``spacerobot.runs`` (imported on use too)
        if not name.startswith("__"):
            try:
                return import_module(f".{name}", __name__)
            except ModuleNotFoundError as exc:
                if exc.name != f"{__name__}.{name}":
                    raise
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module, attr = _LAZY[name]
    value = getattr(import_module(f".{module}", __name__), attr)
    globals()[name] = value  # next time a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "__version__",
    "AccuracyError",
    "ArmMount",
    "BatchError",
    "BatchReport",
    "BoxSatellite",
    "CompareError",
    "EndEffectorTask",
    "FrameNotFound",
    "FunctionTrajectory",
    "Hold",
    "InitialState",
    "InverseKinematicsError",
    "JointLimitError",
    "Line",
    "LiveViewer",
    "Load",
    "LoadSet",
    "ModelError",
    "MountError",
    "MountReport",
    "NonFiniteError",
    "OutputError",
    "Plan",
    "Planner",
    "PlotError",
    "Posture",
    "Pulse",
    "Ramp",
    "Result",
    "ResultError",
    "Robot",
    "RobotOptions",
    "RobotState",
    "Scenario",
    "ScenarioError",
    "Sine",
    "SingularityError",
    "SpaceRobotError",
    "SpaceRobotWarning",
    "Spline",
    "Step",
    "Study",
    "StudyError",
    "Table",
    "TableModel",
    "Trajectory",
    "UnknownArm",
    "UnknownScenario",
    "UserFunctionError",
    "ViewerError",
    "WorkLimitError",
    "available_arms",
    "builtin_scenarios",
    "compare",
    "load_robot",
    "load_scenario",
    "load_study",
    "momentum_matrix",
    "mount",
    "plan_torques",
    "plot_distribution",
    "plot_study",
    "register_metric",
    "register_profile",
    "register_trajectory",
    "replay",
    "run",
    "run_chunk",
    "run_many",
    "run_study",
    "study_from_dict",
    "system_momentum",
    "write_html",
    "write_plots",
]

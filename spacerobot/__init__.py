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
from .batch import BatchReport, run_chunk, run_study
from .dynamics import plan_torques, replay
from .errors import (
    BatchError,
    FrameNotFound,
    InverseKinematicsError,
    JointLimitError,
    ModelError,
    NonFiniteError,
    ResultError,
    ScenarioError,
    SingularityError,
    SpaceRobotError,
    StudyError,
    UnknownScenario,
)
from .loads import Load, LoadSet
from .momentum import momentum as system_momentum
from .momentum import momentum_matrix
from .pipeline import compare, run
from .planner import Plan, Planner
from .results import Result
from .robot import Robot, RobotState, load_robot
from .scenario import InitialState, Scenario, builtin_scenarios, load_scenario
from .study import Study, load_study, study_from_dict
from .studyplot import plot_study
from .tasks import EndEffectorTask
from .trajectories import Hold, Line, Trajectory

__all__ = [
    "__version__",
    "BatchError",
    "BatchReport",
    "EndEffectorTask",
    "FrameNotFound",
    "Hold",
    "InitialState",
    "InverseKinematicsError",
    "JointLimitError",
    "Line",
    "Load",
    "LoadSet",
    "ModelError",
    "NonFiniteError",
    "Plan",
    "Planner",
    "Result",
    "ResultError",
    "Robot",
    "RobotState",
    "Scenario",
    "ScenarioError",
    "SingularityError",
    "SpaceRobotError",
    "Study",
    "StudyError",
    "Trajectory",
    "UnknownScenario",
    "builtin_scenarios",
    "compare",
    "load_robot",
    "load_scenario",
    "load_study",
    "momentum_matrix",
    "plan_torques",
    "plot_study",
    "replay",
    "run",
    "run_chunk",
    "run_study",
    "study_from_dict",
    "system_momentum",
]

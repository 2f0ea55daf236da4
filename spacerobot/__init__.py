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
    CompareError,
    FrameNotFound,
    InverseKinematicsError,
    JointLimitError,
    ModelError,
    MountError,
    NonFiniteError,
    PlotError,
    ResultError,
    ScenarioError,
    SingularityError,
    SpaceRobotError,
    SpaceRobotWarning,
    StudyError,
    UnknownArm,
    UnknownScenario,
    ViewerError,
)
from .loads import Load, LoadSet
from .momentum import momentum as system_momentum
from .momentum import momentum_matrix
from .mount import ArmMount, BoxSatellite, MountReport, available_arms, mount
from .pipeline import compare, run, run_many
from .planner import Plan, Planner
from .plots import write_plots
from .profiles import Pulse, Ramp, Sine, Step, Table
from .redundancy import Posture
from .results import Result
from .robot import Robot, RobotOptions, RobotState, load_robot
from .scenario import InitialState, Scenario, builtin_scenarios, load_scenario
from .study import Study, load_study, study_from_dict
from .studyplot import plot_study
from .tables import TableModel, register_profile, register_trajectory
from .tasks import EndEffectorTask
from .trajectories import FunctionTrajectory, Hold, Line, Spline, Trajectory
from .viewer import LiveViewer, write_html

__all__ = [
    "__version__",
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
    "ViewerError",
    "available_arms",
    "builtin_scenarios",
    "compare",
    "load_robot",
    "load_scenario",
    "load_study",
    "momentum_matrix",
    "mount",
    "plan_torques",
    "plot_study",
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

"""The ``spacerobot`` command: run, compare, plot, list scenarios, inspect a URDF.

Every bad input ends with a one-line ``spacerobot: error: ...`` on stderr and exit status
2; result files are written only after the whole run has succeeded (atomically). When one
momentum mode of ``compare`` fails, the other mode's result is still written and summarised,
then the error names the failing mode (``momentum ignored: ...``).
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import gc
import math
import os
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from .._version import __version__
from ..errors import CompareError, ResultError, SpaceRobotError, one_line, printable
from ..runs.atomic import check_writable_target, write_text_atomic
from .batch import BATCH_COMMANDS, add_batch_parsers

if TYPE_CHECKING:
    from ..inputs.scenario import Scenario
    from ..model.robot import Robot, RobotOptions


def _check_out(out: Path) -> None:
    """Fail before the run (not after it) when ``--out`` cannot be a folder."""
    check_writable_target(out, kind="folder", label="--out", error=ResultError)


def _in_flags(exc: SpaceRobotError, args: argparse.Namespace) -> SpaceRobotError:
    """``exc`` reworded for the command line: its flags, not the library's parameters.

    The library names an output by what it is and its path (``output folder out/x: ...``)
    and a parameter by its Python name (``pass resume=True``); the user gave flags.
    """
    words = {"resume=True": "--resume", "save_results=True": "--save-results",
             "(package_dirs:": "(--package-dir:", "to package_dirs": "with --package-dir",
             "pass the URDF as robot": "pass the URDF (--robot)",
             "give that key as hue": "give that key as --hue",
             "plot kind ": "--kind ", "draw kind ": "draw --kind "}
    command = getattr(args, "command", None)
    out_roles = ("output folder", "output file") + (
        ("figures folder",) if command == "plot" else ())
    if command == "plot":
        words["snapshot view"] = "--view"
    for flag, roles in (("out", out_roles), ("html", ("HTML file",)),
                        ("plots", ("figures folder",)), ("scheduler", ("scheduler",))):
        value = getattr(args, flag, None)
        for role in roles if value is not None else ():
            words[f"{role} {value}:"] = f"--{flag} {value}:"
    if getattr(args, "mesh_quality", None) is not None:
        words["mesh quality "] = "--mesh-quality "
    if getattr(args, "dir", None) is not None:  # batch-plot DIR
        words[f"(run a study into {args.dir} first)"] = \
            f"(run 'spacerobot batch STUDY --out {args.dir}' first)"
    for flag in ("x", "y", "hue"):
        value = getattr(args, flag, None)
        if value is not None:
            words[f": {flag} {value!r} is not a column"] = f": --{flag} {value!r} is not a column"
    message = str(exc)
    for old, new in words.items():
        message = message.replace(old, new)
    if message != str(exc):
        exc.args = (message,)  # same class and attributes: only the words change
    return exc


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got '{text}'")
    return value


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="spacerobot",
        description="Plan the motion of free-floating space robots under external loads "
        "(nonconserved linear and angular momenta).",
    )
    parser.add_argument("--version", action="version", version=f"spacerobot {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("run", help="plan, compute torques and replay one scenario")
    p.add_argument("scenario", metavar="SCENARIO",
                   help="built-in scenario name (see 'scenarios') or a TOML file")
    p.add_argument("--momentum", choices=("considered", "ignored"),
                   help="override the scenario's momentum mode")
    p.add_argument("--dt", type=_positive_float, metavar="S", help="override the time step [s]")
    p.add_argument("--out", required=True, type=Path, metavar="DIR",
                   help="output folder for result.npz")
    add_timeout_option(p)
    _add_output_options(p)
    _add_robot_options(p)

    p = sub.add_parser("compare", help="run a scenario with momentum ignored and considered")
    p.add_argument("scenario", metavar="SCENARIO", help="built-in scenario name or a TOML file")
    p.add_argument("--dt", type=_positive_float, metavar="S", help="override the time step [s]")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="output folder (default: spacerobot-results/SCENARIO); gets "
                   "ignored/result.npz and considered/result.npz")
    add_timeout_option(p)
    _add_output_options(p)
    _add_robot_options(p)

    p = sub.add_parser("view", help="play result files in the browser (meshcat, 127.0.0.1 "
                       "only) or write a self-contained HTML animation")
    p.add_argument("results", nargs="+", type=Path, metavar="RESULT",
                   help="result.npz file(s), at most one per momentum mode, or a compare "
                   "folder; or one URDF (.urdf, .xacro) or built-in model name: the robot "
                   "alone at --joints")
    p.add_argument("--robot", metavar="URDF",
                   help="URDF or built-in model name (default: the one the result records)")
    p.add_argument("--html", type=Path, metavar="FILE",
                   help="write the animation to FILE instead of starting the live viewer")
    _add_mesh_quality_option(p)
    p.add_argument("--speed", type=_positive_float, default=1.0, metavar="X",
                   help="live playback speed factor (default 1)")
    p.add_argument("--loops", type=int, default=None, metavar="N",
                   help="stop after N loops (default: loop until Ctrl-C)")
    p.add_argument("--planned", action="store_true",
                   help="show the planned configurations instead of the replay")
    _add_pose_options(p, "with a URDF: the joint values to show (default: zeros)")
    _add_robot_options(p)

    p = sub.add_parser("plot", help="make the figures from saved results (no re-run)",
                       description="Write the figures of saved results (those of --plots, "
                       "and the condition number when the results have it) into DIR.")
    p.add_argument("results", nargs="+", type=Path, metavar="RESULT",
                   help="result.npz file(s), at most one per momentum mode, their folders, "
                   "or a compare folder")
    p.add_argument("--out", required=True, type=Path, metavar="DIR",
                   help="folder for the figures (created; all written or none)")
    p.add_argument("--format", "--plot-format", dest="plot_format", default="png",
                   metavar="LIST", help="figure formats, comma-separated among png, svg, pdf "
                   "(default png)")
    p.add_argument("--log", action="store_true",
                   help="error plot: |e| [m] on a log axis with the tolerance (both momentum "
                   "modes visible at once)")
    p.add_argument("--view", default="auto", metavar="LIST",
                   help="snapshot views, comma-separated among top, side, front, 3d "
                   "(default auto: chosen from the motion)")
    p.add_argument("--robot", metavar="URDF",
                   help="URDF or built-in model name (default: the one the results record)")

    sub.add_parser("scenarios", help="list the built-in scenarios")

    p = sub.add_parser("info", help="show what the loader finds in a URDF")
    p.add_argument("urdf", metavar="URDF", help="URDF file or built-in model name")
    _add_robot_options(p)
    _add_pose_options(p, "also print the world pose of every end-effector (default and "
                      "candidate) at these joint values")
    _add_template_parser(sub)
    _add_mount_parser(sub)

    add_batch_parsers(sub)  # batch studies: batch, batch-plot
    return parser


def _load_robot_from_args(args: argparse.Namespace) -> Robot:
    """The robot named by ``args.urdf``, loaded with the options of _add_robot_options."""
    return _robot_options(args).load(args.urdf)


def _add_pose_options(p: argparse.ArgumentParser, joints_help: str) -> None:
    p.add_argument("--joints", metavar="Q1,Q2,...",
                   help=f"{joints_help}: one value per joint DOF in model order [rad or m], "
                   "comma-separated (write --joints=-0.5,... when the first is negative)")
    p.add_argument("--base-pose", nargs=6, type=float, default=None,
                   metavar=("X", "Y", "Z", "ROLL", "PITCH", "YAW"),
                   help="satellite pose [m, rad] (default: at the origin, identity rotation)")


def _parse_joints(text: str | None, robot: Robot) -> list[float]:
    """The joint values of ``--joints`` (zeros when not given), one per joint DOF."""
    from ..errors import ModelError

    names = robot.joint_names
    if text is None:
        return [0.0] * len(names)
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ModelError(f"--joints {text}: expected comma-separated numbers, one per "
                         f"joint ({len(names)}: {', '.join(names)})") from None
    if len(values) != len(names):
        raise ModelError(f"--joints: expected {len(names)} values, one per joint in model "
                         f"order ({', '.join(names)}), got {len(values)}")
    if not all(math.isfinite(v) for v in values):
        raise ModelError(f"--joints {text}: every value must be a finite number")
    _say_outside_limits(robot, values)
    return values


def _say_outside_limits(robot: Robot, values: Sequence[float]) -> None:
    """One warning per joint value of ``--joints`` outside its URDF limits (shown anyway)."""
    import numpy as np

    from ..errors import SpaceRobotWarning
    from ..planning.ik import joint_box

    box = joint_box(robot)
    for k in np.flatnonzero(box.outside(np.asarray(values, dtype=float))):
        warnings.warn(f"--joints: joint '{box.names[k]}' = {values[k]:g} is outside its "
                      f"limits [{box.lower[k]:g}, {box.upper[k]:g}] (the pose is shown all "
                      "the same)", SpaceRobotWarning, stacklevel=2)


def _base_pose(args: argparse.Namespace) -> tuple[list[float], list[float]]:
    """``--base-pose X Y Z ROLL PITCH YAW`` as (position [m], rpy [rad])."""
    from ..errors import ModelError

    pose = args.base_pose if args.base_pose is not None else [0.0] * 6
    if not all(math.isfinite(v) for v in pose):
        raise ModelError(f"--base-pose {' '.join(map(str, pose))}: expected 6 finite numbers")
    return list(pose[:3]), list(pose[3:])


def _add_template_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "template", help="write a scenario TOML for a robot that runs as written",
        description="Write a scenario for a URDF: joint values inside the limits, one hold "
        "task per end-effector at its start position, a commented-out load; edit it, then "
        "'spacerobot run FILE --out DIR'.")
    p.add_argument("urdf", metavar="URDF", help="URDF file or built-in model name")
    p.add_argument("--out", required=True, type=Path, metavar="FILE",
                   help="the scenario TOML to write")
    p.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    _add_robot_options(p)


def _add_mount_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "mount", help="mount arms on a satellite and write one combined URDF",
        description="Mount arms (example-robot-data names or URDF files) on a satellite "
        "(a box or a URDF) and write one URDF that Pinocchio and yourdfpy load.")
    p.add_argument("--out", type=Path, metavar="FILE", help="the combined URDF to write")
    sat = p.add_mutually_exclusive_group()
    sat.add_argument("--box", nargs=4, type=float, metavar=("MASS", "SX", "SY", "SZ"),
                     help="a box satellite: mass [kg] and edge lengths [m]; frame at its CoM")
    sat.add_argument("--satellite", type=Path, metavar="URDF", help="a satellite URDF")
    p.add_argument("--inertia", nargs="+", type=float, metavar="I",
                   help="box inertia about its CoM: IXX IYY IZZ [IXY IXZ IYZ] [kg·m²] "
                   "(default: solid box)")
    p.add_argument("--arm", nargs="+", action="append", default=[],
                   metavar="ARM X Y Z ROLL PITCH YAW [prefix=P] [tip=LINK] [fix=J1,J2]",
                   help="one arm (repeat for more): an example-robot-data arm name or an arm "
                   "URDF, its mounting pose in the satellite frame [m, rad], and options")
    p.add_argument("--name", help="robot name (default: the output file's stem)")
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR",
                   help="folder containing the packages of package:// mesh paths (repeatable)")
    p.add_argument("--list-arms", action="store_true",
                   help="list the arms example-robot-data ships and exit")


def _mount_arm(values: list[str], index: int) -> object:
    from ..errors import MountError
    from ..model.mount import ArmMount

    arm, rest = values[0], values[1:]
    where = f"--arm {index} ({arm})"
    numbers = [v for v in rest if "=" not in v]
    options = [v for v in rest if "=" in v]
    if len(numbers) != 6 or rest[:6] != numbers:
        raise MountError(f"{where}: expected 6 numbers X Y Z ROLL PITCH YAW [m, rad] after the "
                         f"arm, then key=value options; got {' '.join(rest) or 'nothing'}")
    try:
        pose = [float(v) for v in numbers]
    except ValueError:
        raise MountError(f"{where}: the pose X Y Z ROLL PITCH YAW must be numbers, got "
                         f"{' '.join(numbers)}") from None
    kwargs: dict[str, object] = {}
    for option in options:
        key, _, value = option.partition("=")
        if key not in ("prefix", "tip", "fix"):
            raise MountError(f"{where}: unknown option '{key}'; valid: prefix, tip, fix")
        if key in kwargs:
            raise MountError(f"{where}: option '{key}' given twice")
        kwargs[key] = [v for v in value.split(",") if v] if key == "fix" else value
    return ArmMount(arm, pose[:3], pose[3:], **kwargs)  # type: ignore[arg-type]


def _cmd_mount(args: argparse.Namespace) -> int:
    from ..errors import MountError
    from ..model.mount import ArmTree, BoxSatellite, available_arms, mount

    if args.list_arms:
        for name, path in available_arms().items():
            tree = ArmTree.read(path)
            dof = len(tree.chain(tree.default_fixed(), name))
            print(f"{name:28s} {dof} DOF  {path}")
        return 0
    if args.out is None:
        raise MountError("--out FILE is required (the combined URDF to write)")
    if args.box is None and args.satellite is None:
        raise MountError("give the satellite: --box MASS SX SY SZ or --satellite URDF")
    if args.inertia is not None and args.box is None:
        raise MountError("--inertia applies to --box only (a URDF satellite has its own)")
    if not args.arm:
        raise MountError("no --arm given; mount at least one arm")
    arms = [_mount_arm(values, i) for i, values in enumerate(args.arm, start=1)]
    satellite = (BoxSatellite(args.box[0], args.box[1:], args.inertia)
                 if args.box is not None else args.satellite)
    report = mount(args.out, satellite, arms, name=args.name,  # type: ignore[arg-type]
                   package_dirs=args.package_dir)
    print(report.summary())
    return 0


def _add_robot_options(p: argparse.ArgumentParser) -> None:
    """The options of loading a robot file (``load_robot``), shared by every subcommand."""
    g = p.add_argument_group("robot file")
    g.add_argument("--package-dir", action="append", default=[], metavar="DIR",
                   help="folder containing the packages of package:// paths (repeatable; "
                   "then ROS_PACKAGE_PATH, then example-robot-data)")
    g.add_argument("--base", metavar="LINK",
                   help="the satellite link (default: the root, or the first link with mass "
                   "below a massless root)")
    g.add_argument("--strict", action="store_true",
                   help="refuse the robot file instead of assuming anything about it")
    g.add_argument("--xacro-arg", action="append", default=[], metavar="NAME:=VALUE",
                   help="an argument of a .xacro file (repeatable)")


def _robot_options(args: argparse.Namespace) -> RobotOptions:
    """The :class:`~spacerobot.model.robot.RobotOptions` the command line gives."""
    from ..model.robot import RobotOptions

    xacro_args: dict[str, str] = {}
    if getattr(args, "xacro_arg", None):
        from ..model.description import parse_xacro_args

        xacro_args = parse_xacro_args(args.xacro_arg)
    return RobotOptions(base=getattr(args, "base", None),
                        strict=bool(getattr(args, "strict", False)),
                        package_dirs=tuple(str(d) for d in getattr(args, "package_dir", ())),
                        xacro_args=tuple(xacro_args.items()))


def _scenario(args: argparse.Namespace) -> Scenario:
    """The scenario of ``args.scenario`` with the command line's robot options on top."""
    from dataclasses import replace

    from ..inputs.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    options = scenario.robot_options.merged(_robot_options(args))
    timeout = getattr(args, "timeout", None)
    return replace(scenario, robot_options=options,
                   timeout=timeout if timeout is not None else scenario.timeout)


def add_timeout_option(p: argparse.ArgumentParser) -> None:
    """Add ``--timeout SECONDS`` (a run's wall-time limit) to a subcommand's parser."""
    p.add_argument("--timeout", type=_positive_float, metavar="SECONDS",
                   help="wall-time limit of a run [s] (overrides [planner] timeout)")


def _add_output_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--html", type=Path, metavar="FILE",
                   help="also write a self-contained HTML animation (meshcat)")
    _add_mesh_quality_option(p)
    p.add_argument("--plots", type=Path, metavar="DIR",
                   help="also write the paper's figures (snapshots, errors, torques, ...)")
    p.add_argument("--plot-format", default="png", metavar="LIST",
                   help="figure formats, comma-separated among png, svg, pdf (default png)")


def _add_mesh_quality_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mesh-quality", metavar="Q",
                   help="triangles per mesh in the browser: full (the mesh files untouched), "
                   "a face budget per mesh (default 5000) or a fraction of each mesh's faces "
                   "(e.g. 0.1)")


def _check_mesh_quality(args: argparse.Namespace, needs_html: bool = True) -> None:
    """Validate --mesh-quality (a one-line error listing the valid forms)."""
    if args.mesh_quality is None:
        return
    from ..errors import ViewerError
    from ..viz.meshes import mesh_quality

    if needs_html and args.html is None:
        raise ViewerError(f"--mesh-quality {args.mesh_quality} applies to the HTML page: "
                          "give --html FILE too")
    mesh_quality(args.mesh_quality)


def _check_outputs(args: argparse.Namespace) -> None:
    """Validate --html / --mesh-quality / --plots / --plot-format before a long run."""
    if getattr(args, "html", None) is not None:
        _check_html(args.html)
    _check_mesh_quality(args)
    if getattr(args, "plots", None) is not None:
        from ..viz.plots import check_plot_target, parse_formats

        parse_formats(args.plot_format)
        check_plot_target(args.plots)  # "figures folder DIR: ..." is said "--plots DIR: ..."


def _check_html(path: Path) -> None:
    from ..viz.viewer import ViewerError

    check_writable_target(path, label="--html", error=ViewerError)


def _prepare_outputs(args: argparse.Namespace,
                     results: dict) -> Callable[[list[Path]], None]:
    """Build the HTML page and the figures in memory; return the function that writes them.

    Any error shows before a file is written; the writes are atomic. The function appends
    each path it wrote to the list it is given (see :func:`_all_or_none`).
    """
    page = figs = None
    if args.html is not None:
        from ..viz.viewer import animation_html

        page = animation_html(results, mesh_quality=args.mesh_quality)
    if args.plots is not None:
        from ..viz.plots import figures, skipped_figures

        figs = figures(results)
        _say_skipped(skipped_figures(results))

    def write(written: list[Path]) -> None:
        if page is not None:
            written.append(write_text_atomic(args.html, page))
        if figs is not None:
            from ..viz.plots import write_figures

            written += write_figures(figs, args.plots, args.plot_format)

    return write


def _missing_folders(folder: Path) -> list[Path]:
    """``folder`` and its ancestors that do not exist yet, deepest first."""
    missing = []
    for path in (folder, *folder.parents):
        if path.exists():
            break
        missing.append(path)
    return missing


@contextlib.contextmanager
def _all_or_none(folders: Sequence[Path | None]) -> Iterator[list[Path]]:
    """The output files of a command: all written, or none left behind.

    The block appends each file it writes to the list it gets. When the block fails (an
    output cannot be written, a full disk, Ctrl-C) those files are removed, and so are the
    output ``folders`` it created (when empty).
    """
    created = [p for folder in folders if folder is not None for p in _missing_folders(folder)]
    written: list[Path] = []
    try:
        yield written
    except BaseException:
        for path in written:
            with contextlib.suppress(OSError):
                path.unlink()
        for path in sorted(set(created), key=lambda p: len(p.parts), reverse=True):
            with contextlib.suppress(OSError):
                path.rmdir()
        raise


def _say_skipped(skipped: dict[str, str]) -> None:
    for name, why in skipped.items():
        print(f"note: figure {name}: {why}")


def _cmd_plot(args: argparse.Namespace) -> int:
    from ..viz.plots import (
        check_plot_target,
        figures,
        load_results,
        parse_formats,
        parse_views,
        skipped_figures,
        write_figures,
    )

    formats = parse_formats(args.plot_format)  # every option checked before any reading
    parse_views(args.view)
    check_plot_target(args.out)
    results = load_results(args.results)
    figs = figures(results, args.robot, log=args.log, views=args.view)
    _say_skipped(skipped_figures(results))
    for path in write_figures(figs, args.out, formats):
        print(f"wrote {path}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from ..runs.pipeline import run
    from ..runs.progress import terminal_progress
    from ..runs.results import format_summary

    _check_out(args.out)
    _check_outputs(args)
    scenario = _scenario(args)
    with terminal_progress() as progress:
        result = run(scenario, args.momentum, args.dt, progress=progress)
    write_outputs = _prepare_outputs(args, {result.mode: result})
    with _all_or_none([args.out, args.plots]) as written:
        written.append(result.save(args.out))
        write_outputs(written)
    print(format_summary({result.mode: result}))
    for path in written:
        print(f"wrote {path}")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from ..runs.pipeline import compare
    from ..runs.results import format_summary

    scenario = _scenario(args)
    out = args.out if args.out is not None else Path("spacerobot-results") / scenario.name
    for mode in ("ignored", "considered"):
        _check_out(out / mode)
    _check_outputs(args)
    from ..runs.progress import terminal_progress

    failed: CompareError | None = None
    with terminal_progress() as progress:
        try:
            results = compare(scenario, args.dt, progress=progress)
        except CompareError as exc:  # keep the mode that succeeded, then report the other
            if not exc.results:
                raise
            failed, results = exc, exc.results
    write_outputs = _prepare_outputs(args, results)
    with _all_or_none([*(out / mode for mode in results), args.plots]) as written:
        written += [result.save(out / mode) for mode, result in results.items()]
        write_outputs(written)
    print(f"{scenario.name}: {scenario.description}")
    print(format_summary(results))
    for path in written:
        print(f"wrote {path}")
    if failed is not None:
        raise failed  # main prints "spacerobot: error: momentum <mode>: ..." and exits 2
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    from ..viz.viewer import LiveViewer, ViewerError, load_for_view, write_html

    if args.loops is not None and args.loops < 0:
        raise ViewerError(f"--loops must be >= 0, got {args.loops}")
    if any(_is_robot_argument(p) for p in args.results):
        return _view_robot(args)
    if args.joints is not None or args.base_pose is not None:
        raise ViewerError("--joints and --base-pose apply to a URDF view (spacerobot view "
                          "URDF), not to results")
    if args.html is not None:
        _check_html(args.html)
    _check_mesh_quality(args, needs_html=False)  # the live viewer takes it too
    results, sources = load_for_view(args.results)
    which = "planned" if args.planned else "simulated"
    options = {"which": which, "sources": sources, "package_dirs": args.package_dir or None,
               "mesh_quality": args.mesh_quality}
    if args.html is not None:
        print(f"wrote {write_html(results, args.html, args.robot, **options)}")
        return 0
    with _stopped_by_signal():
        with LiveViewer(results, args.robot, **options) as viewer:
            print(f"meshcat viewer (127.0.0.1 only): {viewer.url}", flush=True)
            print("playing; Ctrl-C to stop" if args.loops is None else
                  f"playing {args.loops} loop(s)", flush=True)
            viewer.play(speed=args.speed, loops=args.loops)
    return 0


@contextlib.contextmanager
def _stopped_by_signal() -> Iterator[None]:
    """Ctrl-C or SIGTERM ends the live viewer normally (its server is stopped)."""
    import signal

    def terminate(signum: int, frame: object) -> None:
        raise KeyboardInterrupt  # unwinds through the viewer's close()

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    except KeyboardInterrupt:
        print("viewer stopped", file=sys.stderr)  # the normal way to end an endless loop
    finally:
        signal.signal(signal.SIGTERM, previous)


def _is_robot_argument(path: Path) -> bool:
    """A ``view`` argument that names a robot (URDF, xacro, built-in model), not results."""
    from ..model.robot import builtin_models

    if path.suffix.lower() in (".urdf", ".xacro"):
        return True
    return not path.exists() and not path.suffix and str(path) in builtin_models()


def _view_robot(args: argparse.Namespace) -> int:
    """``spacerobot view URDF``: the robot alone at ``--joints``, live or as a page."""
    import time

    from ..viz.viewer import LiveViewer, ViewerError, pose_result, write_html

    if len(args.results) != 1:
        raise ViewerError(f"view a robot alone: give one URDF or model name, not "
                          f"{len(args.results)} arguments ({' '.join(map(str, args.results))})")
    if args.robot is not None or args.planned:
        raise ViewerError("--robot and --planned apply to results, not to a URDF view")
    if args.html is not None:
        _check_html(args.html)
    _check_mesh_quality(args, needs_html=False)
    args.urdf = str(args.results[0])
    robot = _load_robot_from_args(args)
    joints = _parse_joints(args.joints, robot)
    base_position, base_rpy = _base_pose(args)
    import numpy as np
    import pinocchio as pin

    q = robot.configuration(base_position, pin.rpy.rpyToMatrix(np.array(base_rpy)), joints)
    pose = pose_result(robot, q)
    if args.html is not None:
        written = write_html(pose, args.html, robot, package_dirs=robot.package_dirs,
                             mesh_quality=args.mesh_quality)
        print(f"wrote {written}")
        return 0
    with _stopped_by_signal():
        with LiveViewer(pose, robot, package_dirs=robot.package_dirs,
                        mesh_quality=args.mesh_quality) as viewer:
            print(f"meshcat viewer (127.0.0.1 only): {viewer.url}", flush=True)
            if args.loops is not None:
                print(f"showing the pose ({args.loops} loop(s))", flush=True)
                viewer.play(loops=args.loops)
                return 0
            print("showing the pose; Ctrl-C to stop", flush=True)
            while True:
                time.sleep(3600.0)
    return 0


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from ..inputs.scenario import builtin_scenarios, load_scenario

    for name, path in builtin_scenarios().items():
        print(f"{name:10s} {load_scenario(path).description}  ({path})")
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from ..errors import SpaceRobotWarning

    with warnings.catch_warnings():  # the report lists them
        warnings.simplefilter("ignore", SpaceRobotWarning)
        robot = _load_robot_from_args(args)
    if args.joints is None and args.base_pose is None:
        print(robot.report())
        return 0
    joints = _parse_joints(args.joints, robot)  # before printing: a bad value prints nothing
    base_position, base_rpy = _base_pose(args)
    poses = robot.end_effector_poses(joints, base_position, base_rpy)
    print(robot.report())
    print(_pose_lines(robot, joints, base_position, base_rpy, poses))
    return 0


def _cmd_template(args: argparse.Namespace) -> int:
    from ..errors import ScenarioError
    from ..model.template import scenario_template

    out: Path = check_writable_target(args.out, label="--out", error=ScenarioError)
    if out.exists() and not args.force:
        raise ScenarioError(f"--out {out}: exists; pass --force to overwrite it")
    options = _robot_options(args)
    text = scenario_template(args.urdf, out, robot=options.load(args.urdf), options=options)
    print(f"wrote {write_text_atomic(out, text)}")
    return 0


def _number(x: float) -> str:
    """A coordinate to 1e-12, without trailing zeros (and without '-0')."""
    text = f"{float(x) + 0.0:.12f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _vector(values: Sequence[float]) -> str:
    return "[" + ", ".join(_number(v) for v in values) + "]"


def _pose_lines(robot: Robot, joints: Sequence[float], base_position: Sequence[float],
                base_rpy: Sequence[float], poses: dict) -> str:
    """The end-effector poses of ``info --joints``, arm by arm."""
    lines = [f"end-effector poses (world) at joints {_vector(joints)} [rad or m], satellite "
             f"at {_vector(base_position)} m, rpy {_vector(base_rpy)} rad:"]
    for arm in robot.arms:
        for name in [n for n in poses if robot.arm_of_frame(n) == arm.name]:
            position, rpy = poses[name]
            kind = "default" if name == arm.tip_frame else "candidate"
            lines.append(f"  {arm.name}: {name} ({kind})  position {_vector(position)} m  "
                         f"rpy {_vector(rpy)} rad")
    return "\n".join(lines)


_COMMANDS = {"run": _cmd_run, "compare": _cmd_compare, "plot": _cmd_plot,
             "scenarios": _cmd_scenarios,
             "info": _cmd_info, "mount": _cmd_mount, "view": _cmd_view,
             "template": _cmd_template}
_COMMANDS.update(BATCH_COMMANDS)


def _show_warning(message: Warning | str, category: type[Warning], filename: str,
                  lineno: int, file: object = None, line: str | None = None) -> None:
    """What spacerobot assumed: one ``spacerobot: warning: ...`` line on stderr."""
    from ..errors import SpaceRobotWarning

    if issubclass(category, SpaceRobotWarning):
        print(f"spacerobot: warning: {one_line(str(message))}", file=sys.stderr, flush=True)
    else:
        _PREVIOUS_SHOWWARNING(message, category, filename, lineno, file, line)


_PREVIOUS_SHOWWARNING = warnings.showwarning
_FREEZE_AT_EXIT: list[bool] = []  # registered once per process


def _freeze_at_exit() -> None:
    """At interpreter exit, keep the collector off the objects of the command.

    Tearing the modules down, CPython's cyclic collector walks every object still alive,
    several times: after a run some 45,000 (Pinocchio's, pydantic's validators, numpy's),
    ~0.1 s of CPU between the last line printed and the end of the process. ``gc.freeze()``
    in an exit handler puts them out of its reach; their memory goes back to the system
    with the process. Exit handlers registered before this one still run (after it), and
    files are closed and flushed as before (the command writes and closes its files;
    Python flushes stdout and stderr itself).
    """
    if not _FREEZE_AT_EXIT:
        atexit.register(gc.freeze)
        _FREEZE_AT_EXIT.append(True)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``spacerobot`` command; returns the exit status."""
    _freeze_at_exit()
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        return _main(args)
    except KeyboardInterrupt:  # Ctrl-C: the command's outputs are all written or none
        print(f"spacerobot: {args.command}: interrupted", file=sys.stderr)
        return 130


def _main(args: argparse.Namespace) -> int:
    try:
        from ..errors import SpaceRobotWarning

        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            warnings.simplefilter("default", SpaceRobotWarning)  # each distinct one once
            return _dispatch(args)
    except SpaceRobotError as exc:
        print(f"spacerobot: error: {printable(_in_flags(exc, args))}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`: stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1


def _dispatch(args: argparse.Namespace) -> int:
    status = _COMMANDS[args.command](args)
    sys.stdout.flush()  # a closed pipe shows here, not at interpreter exit
    return status


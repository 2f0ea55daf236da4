"""Robots that others wrote: each URDF quirk other tools accept loads with exactly its
warning, plans a line task in both momentum modes and replays to the tolerance; strict mode
refuses it with every problem listed; assumed inertias change nothing they should not."""

from __future__ import annotations

import os
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.inputs.scenario import DEFAULT_TOLERANCE

# -- a planar dual-arm robot with switchable quirks --------------------------------------------
_FULL = 'ixx="{a}" ixy="0" ixz="0" iyy="{a}" iyz="0" izz="{a}"'


def _link(name: str, mass: float, inertia: str, com: float = 0.0) -> str:
    return (f'<link name="{name}"><inertial><origin xyz="{com} 0 0"/><mass value="{mass}"/>'
            f'<inertia {inertia}/></inertial></link>')


def _joint(name: str, parent: str, child: str, xyz: str, kind: str = "revolute",
           limit: str | None = '<limit lower="-3" upper="3" effort="50" velocity="5"/>',
           axis: str = "0 0 1") -> str:
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>{limit or ""}</joint>')


#: quirk -> the words of its one warning (None: no warning at load)
QUIRKS = {
    "zero_mass_inertia": ("link 'arm1_flange'", "zero mass with a nonzero inertia",
                          "folded into 'arm1_link2'"),
    "planar_only": ("link 'arm1_link1'", "planar-only inertia", "the robot is planar"),
    "no_limit": ("joint 'arm1_joint1'", "revolute joint without <limit>",
                 "treated as unlimited"),
    "limit_without_bounds": ("joint 'arm2_joint1'", "<limit> without 'lower' and 'upper'",
                             "treated as unlimited"),
    "psd_rounding": ("link 'arm2_link1'", "physical only within rounding",
                     "eigenvalues clipped"),
    "triangle": ("link 'sensor'", "triangle inequality on a 0.01 kg link",
                 "nearest physical tensor"),
    "not_psd": ("link 'antenna'", "not positive semi-definite on a 1e-06 kg link",
                "nearest physical tensor"),
    "massless_root": ("link 'world'", "root link without mass", "the satellite is 'satellite'",
                      "2.5 m from it"),
    "inert_joint": ("joint 'arm1_finger'", "moves no inertia", "fixed at 0"),
    "no_tip": None,  # said when a task uses the default end-effector, not at load
}


def quirky_urdf(quirks: set[str], tilt: bool = False, ixx: float | None = None) -> str:
    """The test robot with the given quirks (``tilt``: arm2's elbow axis tilted)."""
    parts = ['<robot name="quirky">']
    if "massless_root" in quirks:
        parts += ['<link name="world"/>',
                  '<joint name="world_to_satellite" type="fixed"><parent link="world"/>'
                  '<child link="satellite"/><origin xyz="2.5 0 0"/></joint>']
    parts.append(_link("satellite", 50.0, _FULL.format(a=2.0)))
    planar = 'ixx="{x}" ixy="0" ixz="0" iyy="{y}" iyz="0" izz="0.05"'
    link1 = (planar.format(x=0, y=0) if "planar_only" in quirks else
             planar.format(x=ixx, y=ixx) if ixx is not None else _FULL.format(a=0.05))
    for arm, y in (("arm1", 0.3), ("arm2", -0.3)):
        limit: str | None = '<limit lower="-3" upper="3" effort="50" velocity="5"/>'
        if arm == "arm1" and "no_limit" in quirks:
            limit = None
        if arm == "arm2" and "limit_without_bounds" in quirks:
            limit = '<limit effort="50" velocity="5"/>'
        parts.append(_joint(f"{arm}_joint1", "satellite", f"{arm}_link1", f"0.5 {y} 0",
                            limit=limit))
        inertia = link1 if arm == "arm1" else _FULL.format(a=0.05)
        if arm == "arm2" and "psd_rounding" in quirks:  # moments -5e-9, 0.05, 0.05 + 5e-9
            inertia = ('ixx="0.025" ixy="0.025000005" ixz="0" iyy="0.025" iyz="0" izz="0.05"')
        parts.append(_link(f"{arm}_link1", 2.0, inertia, com=0.25))
        axis = "0 0.2 1" if (tilt and arm == "arm2") else "0 0 1"
        parts.append(_joint(f"{arm}_joint2", f"{arm}_link1", f"{arm}_link2", "0.5 0 0",
                            axis=axis))
        parts.append(_link(f"{arm}_link2", 1.0, _FULL.format(a=0.02), com=0.25))
        if not (arm == "arm2" and "no_tip" in quirks):
            parts += [f'<link name="{arm}_ee"/>',
                      f'<joint name="{arm}_ee_joint" type="fixed"><parent link="{arm}_link2"/>'
                      f'<child link="{arm}_ee"/><origin xyz="0.5 0 0"/></joint>']
    if "zero_mass_inertia" in quirks:
        parts += [_link("arm1_flange", 0.0, _FULL.format(a=0.001)),
                  '<joint name="arm1_flange_joint" type="fixed"><parent link="arm1_link2"/>'
                  '<child link="arm1_flange"/><origin xyz="0.45 0 0"/></joint>']
    if "triangle" in quirks:
        parts += [_link("sensor", 0.01, 'ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" '
                                        'izz="5e-6"'),
                  '<joint name="sensor_joint" type="fixed"><parent link="satellite"/>'
                  '<child link="sensor"/><origin xyz="0 0 0"/></joint>']
    if "not_psd" in quirks:  # tiago's antenna tensor
        parts += [_link("antenna", 1e-6, 'ixx="2.371e-08" ixy="6.119e-08" ixz="1.179e-08" '
                                         'iyy="2.833e-08" iyz="7.74e-09" izz="3.849e-08"'),
                  '<joint name="antenna_joint" type="fixed"><parent link="satellite"/>'
                  '<child link="antenna"/><origin xyz="0 0 0"/></joint>']
    if "inert_joint" in quirks:
        parts += ['<link name="arm1_finger_link"/>',
                  _joint("arm1_finger", "arm1_link2", "arm1_finger_link", "0.5 0 0",
                         kind="prismatic", axis="1 0 0",
                         limit='<limit lower="0" upper="0.04" effort="5" velocity="1"/>')]
    return "\n".join(parts + ["</robot>"])


def _write(tmp_path: Path, text: str, name: str = "quirky.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _load(path: Path, **kwargs) -> tuple[sr.Robot, list[str]]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = sr.load_robot(path, **kwargs)
    return robot, [str(w.message) for w in caught if issubclass(w.category,
                                                                 sr.SpaceRobotWarning)]


def _scenario(path: Path, robot: sr.Robot, momentum: str) -> sr.Scenario:
    """Both tips on short in-plane lines from a bent start, a push on the satellite."""
    joints = np.array([0.6, -1.2, -0.6, 1.2])
    frames = [robot.default_end_effectors()[i] for i in range(2)]
    state = robot.state(robot.configuration(joints=joints))
    tasks = []
    for i, frame in enumerate(frames):
        # without a tip frame arm2's default is its last link's origin (the elbow): the
        # task then tracks the hand through an offset, as the warning advises
        offset = np.array([0.5, 0.0, 0.0]) if frame == "arm2_link2" else np.zeros(3)
        start = state.frame_position(frame) + state.frame_rotation(frame) @ offset
        tasks.append(sr.EndEffectorTask(
            frame=None if i == 1 else frame,  # arm2 by default (its tip may be chosen)
            trajectory=sr.Line(start, start + np.array([0.04, -0.03 * (1 - 2 * i), 0.0]),
                               0.3, 0.4, 0.3), offset=offset))
    loads = [sr.Load("satellite", force=(0.4, -0.2, 0.0), moment=(0.0, 0.0, 0.05)),
             sr.Load(frames[0], force=(0.0, 0.3, 0.0))]
    # max_step: with the default (0.02 s) this robot's replay drifts to 5.9e-7 m, 30x the
    # default tolerance, even without loads (the error grows linearly from t = 0; it falls
    # as h^5.8 with the step): the tolerance is not yet a promise (issue "Honest results").
    # At 0.005 s it is 1.8e-9 m, so the quirks' effect on tracking shows against 2e-8 m.
    return sr.Scenario(name="quirky", robot=path, tasks=tasks, loads=loads, duration=1.0,
                       dt=0.01, momentum=momentum, initial=sr.InitialState(joints=joints),
                       max_step=0.005)


@pytest.mark.parametrize("quirk", sorted(QUIRKS))
def test_each_quirk_alone_loads_with_its_warning_plans_and_strict_refuses(
        tmp_path: Path, quirk: str, capfd: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, quirky_urdf({quirk}))
    robot, said = _load(path)
    expected = QUIRKS[quirk]
    if expected is None:
        assert said == []
    else:
        assert len(said) == 1, said
        for part in (str(path), *expected):
            assert part in said[0], (part, said[0])
    for mode in ("ignored", "considered"):
        scenario = _scenario(path, robot, mode)
        if mode == "ignored":  # its claim is a miss of ~9 mm (> 1e-5 m): the default step
            scenario = replace(scenario, max_step=None)  # (drift 6e-7 m) is fine, 40 % less
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = sr.run(scenario, robot=robot)
        run_said = [str(w.message) for w in caught if issubclass(w.category,
                                                                 sr.SpaceRobotWarning)]
        if quirk == "no_tip":  # the default end-effector of arm2 is its last link's origin
            assert len(run_said) == 1 and "no tip frame" in run_said[0]
            assert "'arm2_link2'" in run_said[0] and "offset" in run_said[0]
        else:
            assert run_said == []
        error = np.nanmax(result.max_ee_error())
        if mode == "considered":
            assert error <= DEFAULT_TOLERANCE, error
        else:
            assert error > 1e-5  # the loads push the ignored plan off: a real difference
    if expected is None:
        return
    with pytest.raises(sr.ModelError) as info:
        sr.load_robot(path, strict=True)
    assert expected[0] in str(info.value) and "fix:" in str(info.value)
    assert main(["info", str(path), "--strict"]) == 2
    assert expected[0] in capfd.readouterr().err


def test_all_quirks_together_in_one_call_and_strict_lists_every_problem(
        tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, quirky_urdf(set(QUIRKS)))
    robot, said = _load(path)
    expected = [words for words in QUIRKS.values() if words is not None]
    assert len(said) == len(expected), said
    for words in expected:
        assert sum(all(w in line for w in words) for line in said) == 1, words
    assert robot.plane is not None and robot.root_link == "satellite"
    assert robot.joint_names == ("arm1_joint1", "arm1_joint2", "arm2_joint1", "arm2_joint2")
    result = sr.run(_scenario(path, robot, "considered"), robot=robot)
    assert np.nanmax(result.max_ee_error()) <= DEFAULT_TOLERANCE
    with pytest.raises(sr.ModelError) as info:
        sr.load_robot(path, strict=True)
    message = str(info.value)
    lines = message.splitlines()
    assert lines[0].endswith(f"{len(expected)} problems (strict: nothing is assumed):")
    assert len(lines) == len(expected) + 1
    for words in expected:
        assert sum(words[0] in line and "fix:" in line for line in lines[1:]) == 1, words
    assert all("(line " in line for line in lines[1:])
    # the CLI shows the same list and exits 2
    assert main(["info", str(path), "--strict"]) == 2
    err = capfd.readouterr().err
    assert err.startswith("spacerobot: error: ") and err.count("fix:") == len(expected)
    # without --strict `info` lists every warning once, in its report
    assert main(["info", str(path)]) == 0
    out, err = capfd.readouterr()
    assert err == "" and f"warnings: {len(expected) + 1}" in out  # + the arm2 tip note


def test_warnings_are_said_once_on_the_command_line(tmp_path: Path,
                                                    capfd: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, quirky_urdf({"no_limit", "triangle", "no_tip"}))
    robot = sr.load_robot(path)
    scenario = path.parent / "s.toml"
    start1 = robot.state(robot.configuration(joints=[0.6, -1.2, -0.6, 1.2]))
    p1, p2 = (start1.frame_position(f) for f in ("arm1_ee", "arm2_link2"))
    scenario.write_text(
        f'robot = "{path.name}"\nduration = 0.5\ndt = 0.05\n'
        f"[initial]\njoints = [0.6, -1.2, -0.6, 1.2]\n"
        f'[[tasks]]\nframe = "arm1_ee"\ntrajectory = {{ type = "hold", position = '
        f"{p1.tolist()} }}\n"
        f'[[tasks]]\ntrajectory = {{ type = "hold", position = {p2.tolist()} }}\n')
    capfd.readouterr()
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 0
    err = capfd.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("spacerobot: warning: ")]
    assert len(lines) == 3, err
    assert sum("without <limit>" in line for line in lines) == 1
    assert sum("triangle inequality" in line for line in lines) == 1
    assert sum("no tip frame" in line for line in lines) == 1
    assert main(["run", str(scenario), "--out", str(tmp_path / "out2"), "--strict"]) == 2
    err = capfd.readouterr().err
    assert "2 problems (strict" in err and not (tmp_path / "out2").exists()


# -- the assumptions change nothing they should not ----------------------------------------------
def test_zero_mass_inertia_on_a_fixed_joint_is_folded_into_the_parent(tmp_path: Path) -> None:
    quirky, _ = _load(_write(tmp_path, quirky_urdf({"zero_mass_inertia"})))
    plain, _ = _load(_write(tmp_path, quirky_urdf(set()), "plain.urdf"))
    # by hand: the flange's tensor (0.001 I, about any point: no mass) added to arm1_link2
    model = plain.model.copy()
    jid = model.getJointId("arm1_joint2")
    inertia = model.inertias[jid]
    model.inertias[jid] = pin.Inertia(inertia.mass, inertia.lever,
                                      inertia.inertia + 0.001 * np.eye(3))
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = plain.configuration(rng.normal(size=3), pin.rpy.rpyToMatrix(rng.normal(size=3)),
                                rng.uniform(-2, 2, size=4))
        m1 = pin.crba(quirky.model, quirky.data, q)
        m2 = pin.crba(model, model.createData(), q)
        assert np.abs(np.triu(m1) - np.triu(m2)).max() <= 1e-12
        without = pin.crba(plain.model, plain.data, q)  # the flange's inertia is there
        assert np.abs(np.triu(m1) - np.triu(without)).max() > 1e-4


@pytest.mark.parametrize("ixx", [0.025, 0.04, 0.3])
def test_planar_only_robot_in_the_plane_has_the_torques_of_any_valid_completion(
        tmp_path: Path, ixx: float) -> None:
    planar, said = _load(_write(tmp_path, quirky_urdf({"planar_only"})))
    assert planar.plane is not None and np.allclose(np.abs(planar.plane.normal), [0, 0, 1])
    full, _ = _load(_write(tmp_path, quirky_urdf(set(), ixx=ixx), "full.urdf"))
    assert full.plane is None
    a = sr.run(_scenario(tmp_path / "quirky.urdf", planar, "considered"), robot=planar)
    b = sr.run(_scenario(tmp_path / "full.urdf", full, "considered"), robot=full)
    scale = np.abs(b.tau).max()
    assert scale > 1e-3
    assert np.abs(a.tau - b.tau).max() <= 1e-9 * max(1.0, scale)
    assert np.abs(a.q - b.q).max() <= 1e-9


def test_planar_robot_refuses_what_leaves_its_plane(tmp_path: Path) -> None:
    tilted, _ = _load(_write(tmp_path, quirky_urdf({"planar_only"}, tilt=True)))
    scenario = _scenario(tmp_path / "quirky.urdf", tilted, "considered")
    with pytest.raises(sr.ScenarioError, match="joint 'arm2_joint2' turns about.*leaves the "
                                               "plane.*planar-only inertias on arm1_link1"):
        sr.run(scenario, robot=tilted)
    planar, _ = _load(_write(tmp_path, quirky_urdf({"planar_only"}), "flat.urdf"))
    base = _scenario(tmp_path / "flat.urdf", planar, "considered")
    from dataclasses import replace
    up = replace(base, tasks=[replace(base.tasks[0], axes=["x", "y", "z"]), base.tasks[1]])
    with pytest.raises(sr.ScenarioError, match="tasks\\[0\\].*tracks axis 'z'.*leaves the plane"):
        sr.run(up, robot=planar)
    lift = replace(base, loads=[sr.Load("satellite", force=(0.0, 0.0, 1.0))])
    with pytest.raises(sr.ScenarioError, match="loads at t = 0 s leave the plane.*force along "
                                               "it 1 N"):
        sr.run(lift, robot=planar)
    high = replace(base, loads=[sr.Load("satellite", force=(1.0, 0.0, 0.0), point=(0, 0, 0.2))])
    with pytest.raises(sr.ScenarioError, match="moment across it"):
        sr.run(high, robot=planar)
    spin = replace(base, initial=replace(base.initial, momentum=(0, 0, 0, 0.5, 0, 0)))
    with pytest.raises(sr.ScenarioError, match="initial.momentum has components out of"):
        sr.run(spin, robot=planar)


def test_massless_world_root_reports_the_satellite_pose(tmp_path: Path) -> None:
    rooted, said = _load(_write(tmp_path, quirky_urdf({"massless_root"})))
    plain, _ = _load(_write(tmp_path, quirky_urdf(set()), "plain.urdf"))
    assert rooted.root_link == "satellite" and not rooted.model.existFrame("world")
    assert len(said) == 1 and "2.5 m" in said[0]
    scenario = _scenario(tmp_path / "quirky.urdf", rooted, "considered")
    a = sr.run(scenario, robot=rooted)
    b = sr.run(_scenario(tmp_path / "plain.urdf", plain, "considered"), robot=plain)
    # the free-flyer is the satellite body: its pose is the satellite's, as for the plain file
    assert np.abs(a.q - b.q).max() <= 1e-12
    end = rooted.state(a.q[-1]).frame_pose("satellite")
    assert np.allclose(end.translation, a.q[-1][:3], atol=1e-15)
    for key in ("final_base_position", "final_base_rpy"):
        assert np.allclose(a.summary()[key], b.summary()[key], rtol=0, atol=1e-12)


def test_base_option_chooses_the_satellite_and_unknown_base_lists_close_names(
        tmp_path: Path) -> None:
    path = _write(tmp_path, quirky_urdf({"massless_root", "triangle"}))
    robot, said = _load(path, base="sensor")
    assert robot.root_link == "sensor" and not any("root link without mass" in s for s in said)
    with pytest.raises(sr.ModelError, match="base link 'sensr' is not in the file; closest: "
                                            "sensor"):
        sr.load_robot(path, base="sensr")
    with pytest.raises(sr.ModelError, match="hangs from the revolute joint 'arm1_joint1'"):
        sr.load_robot(path, base="arm1_link1")


# -- robots of example-robot-data ----------------------------------------------------------------
def _erd(name: str) -> Path:
    import example_robot_data as erd

    loader = erd.ROBOTS[name]
    sub = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    return Path(erd.getModelPath(sub), sub)


def test_baxter_and_talos_load_with_trunk_and_recognisable_arm_names() -> None:
    baxter, said = _load(_erd("baxter"))
    assert baxter.root_link == "torso"
    assert [a.name for a in baxter.arms] == ["head", "left", "right"]
    assert any("root link without mass; the satellite is 'torso'" in s for s in said)
    talos, _ = _load(_erd("talos"))
    assert talos.root_link == "base_link"
    assert [a.name for a in talos.arms] == ["leg_left", "leg_right", "torso"]


def test_tiago_loads_with_a_warning() -> None:
    tiago, said = _load(_erd("tiago"))
    assert tiago.root_link == "base_link"
    assert any("base_antenna_left_link" in s and "nearest physical tensor" in s for s in said)
    with pytest.raises(sr.ModelError, match="problems \\(strict"):
        sr.load_robot(_erd("tiago"), strict=True)


# -- what a new user met (review) ----------------------------------------------------------------
def test_template_of_a_robot_loaded_with_options_runs_as_written(tmp_path: Path) -> None:
    path = _write(tmp_path, quirky_urdf({"massless_root", "triangle"}))
    out = tmp_path / "s.toml"
    assert main(["template", str(path), "--base", "satellite", "--strict", "--out", str(out)]) \
        == 2  # strict refuses the triangle inequality, and nothing is written
    assert not out.exists()
    assert main(["template", str(path), "--base", "satellite", "--out", str(out)]) == 0
    text = out.read_text()
    assert "[robot_options]" in text and 'base = "satellite"' in text
    assert main(["run", str(out), "--out", str(tmp_path / "run")]) == 0
    assert (tmp_path / "run" / "result.npz").is_file()


def test_a_near_zero_tensor_is_a_point_mass_not_a_repair(tmp_path: Path) -> None:
    text = quirky_urdf(set()).replace(
        "</robot>", _link("camera", 1.3, 'ixx="0" ixy="0" ixz="2.4e-35" iyy="0" iyz="0" izz="0"')
        + '<joint name="camera_joint" type="fixed"><parent link="satellite"/>'
          '<child link="camera"/><origin xyz="0.1 0 0.2"/></joint></robot>')
    robot, said = _load(_write(tmp_path, text))
    assert said == []
    assert any("point mass (1.3 kg" in f and "taken as zero" in f for f in robot.facts)
    sr.load_robot(tmp_path / "quirky.urdf", strict=True)  # nothing to refuse


def test_fingers_that_move_no_inertia_are_said_once_per_chain(tmp_path: Path) -> None:
    fingers = "".join(
        f'<link name="arm1_f{k}"/>' + _joint(f"arm1_finger{k}", "arm1_link2", f"arm1_f{k}",
                                             "0.5 0 0", kind="prismatic", axis="1 0 0",
                                             limit='<limit lower="0" upper="0.04" effort="5" '
                                                   'velocity="1"/>')
        for k in range(4))
    robot, said = _load(_write(tmp_path, quirky_urdf(set()).replace("</robot>",
                                                                    fingers + "</robot>")))
    assert len(said) == 1 and "as do 3 more joints of its chain" in said[0]
    assert robot.nj == 4


def test_view_draws_a_robot_whose_meshes_are_missing(tmp_path: Path) -> None:
    text = quirky_urdf(set()).replace(
        '<link name="arm1_ee"/>', '<link name="arm1_ee"><visual><geometry>'
        '<mesh filename="meshes/nothere.stl"/></geometry></visual></link>')
    text = text.replace('<link name="satellite">', '<link name="satellite"><visual><geometry>'
                        '<box size="0.5 0.5 0.5"/></geometry></visual>')
    path = _write(tmp_path, text)
    html = tmp_path / "v.html"
    assert main(["view", str(path), "--html", str(html)]) == 0
    assert html.is_file() and html.stat().st_size > 1000


def test_an_arm_checked_alone_keeps_its_root_and_says_nothing_of_a_satellite() -> None:
    from spacerobot.model.loading import load_robot_checks

    said = load_robot_checks(_erd("xarm7"))  # root 'world' is massless: fine for an arm
    assert not any("root link without mass" in line for line in said)
    _, on_its_own = _load(_erd("xarm7"))  # as a whole robot, the satellite is chosen
    assert any("the satellite is 'link_base'" in line for line in on_its_own)

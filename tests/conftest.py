"""Shared test fixtures: a 3-D dual-arm free-floating robot built in code.

:func:`build_3d_robot` assembles, with Pinocchio's model-building API (no URDF), a
satellite of 50 kg with a full (non-diagonal) inertia tensor and its CoM at the root frame,
carrying

* ``arm3`` — a 3-DOF arm (yaw, pitch, pitch) mounted at ``(0.45, 0.32, 0.12)`` m with
  roll-pitch-yaw ``(0.3, -0.2, 0.4)`` rad, end-effector frame ``arm3_ee``;
* ``arm6`` — a 6-DOF arm (yaw, pitch, pitch, then a roll-pitch-roll wrist) mounted at
  ``(-0.40, -0.28, 0.22)`` m with roll-pitch-yaw ``(-0.5, 0.25, -0.7)`` rad, end-effector
  frame ``arm6_ee``.

Every link has its CoM off the joint axis and a full inertia tensor; joint placements have
small lateral offsets, so that nothing is planar or symmetric by accident. The model is
wrapped as :class:`spacerobot.Robot` (free-flyer at joint 1, gravity set to zero).

:data:`Q3D_JOINTS` is a start configuration away from singularities (elbows bent, wrist
pitch away from 0, tips off the shoulder axes); :func:`task_singular_values` gives the
singular values of the fixed-base task Jacobians there (condition numbers ≈ 3.3 for the
3-DOF position task and ≈ 9.6 for the 6-DOF pose task; asserted in
``physics/test_conservation_and_3d.py``); :func:`cumulative_simpson` integrates
samples for the momentum balance checks.
"""

from __future__ import annotations

import os
import runpy
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import spacerobot as sr

#: Joint angles of the start configuration [rad], model order (arm3 then arm6).
Q3D_JOINTS = np.array([0.4, -0.6, 1.3,          # arm3: yaw, pitch, elbow
                       -0.3, -0.5, 1.2, 0.4, 0.9, -0.3])  # arm6: yaw, pitch, elbow, wrist

SATELLITE_MASS = 50.0
SATELLITE_INERTIA = np.array([[4.2, 0.35, -0.25],
                              [0.35, 3.6, 0.18],
                              [-0.25, 0.18, 5.1]])


def _spd_inertia(principal: tuple[float, float, float], rpy: tuple[float, float, float]
                 ) -> np.ndarray:
    """A valid (triangle-inequality) rotational inertia with rotated principal axes."""
    a, b, c = principal
    assert a + b > c and b + c > a and a + c > b
    rot = pin.rpy.rpyToMatrix(np.array(rpy))
    return rot @ np.diag(principal) @ rot.T


def _add_link(model: pin.Model, parent: int, joint_model, name: str, placement: pin.SE3,
              mass: float, lever: tuple[float, float, float],
              principal: tuple[float, float, float], rpy: tuple[float, float, float],
              parent_frame: int) -> tuple[int, int]:
    jid = model.addJoint(parent, joint_model, placement, name)
    jframe = model.addJointFrame(jid, parent_frame)
    model.appendBodyToJoint(jid, pin.Inertia(mass, np.array(lever), _spd_inertia(principal, rpy)),
                            pin.SE3.Identity())
    bframe = model.addBodyFrame(name.replace("_j", "_link"), jid, pin.SE3.Identity(), jframe)
    return jid, bframe


def build_3d_robot() -> sr.Robot:
    """Build the 3-D dual-arm robot described in the module docstring (fresh each call)."""
    model = pin.Model()
    model.name = "dual_arm_3d"
    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    root_frame = model.addJointFrame(root, 0)
    model.appendBodyToJoint(root, pin.Inertia(SATELLITE_MASS, np.zeros(3), SATELLITE_INERTIA),
                            pin.SE3.Identity())
    sat_frame = model.addBodyFrame("satellite", root, pin.SE3.Identity(), root_frame)

    # -- arm3: yaw - pitch - pitch ------------------------------------------------------
    mount3 = pin.SE3(pin.rpy.rpyToMatrix(np.array([0.3, -0.2, 0.4])),
                     np.array([0.45, 0.32, 0.12]))
    j, f = _add_link(model, root, pin.JointModelRZ(), "arm3_j1", mount3,
                     2.0, (0.01, -0.015, 0.06), (0.012, 0.010, 0.006), (0.2, 0.1, -0.3), sat_frame)
    j, f = _add_link(model, j, pin.JointModelRY(), "arm3_j2",
                     pin.SE3(np.eye(3), np.array([0.0, 0.02, 0.12])),
                     3.2, (0.24, 0.015, -0.01), (0.004, 0.065, 0.063), (0.1, -0.05, 0.15), f)
    j, f = _add_link(model, j, pin.JointModelRY(), "arm3_j3",
                     pin.SE3(np.eye(3), np.array([0.5, -0.015, 0.0])),
                     1.8, (0.21, -0.01, 0.02), (0.002, 0.031, 0.030), (-0.1, 0.2, 0.05), f)
    model.addBodyFrame("arm3_ee", j, pin.SE3(np.eye(3), np.array([0.45, 0.0, 0.01])), f)

    # -- arm6: yaw - pitch - pitch - roll - pitch - roll -----------------------------------
    mount6 = pin.SE3(pin.rpy.rpyToMatrix(np.array([-0.5, 0.25, -0.7])),
                     np.array([-0.40, -0.28, 0.22]))
    j, f = _add_link(model, root, pin.JointModelRZ(), "arm6_j1", mount6,
                     2.5, (-0.01, 0.012, 0.07), (0.015, 0.013, 0.008), (-0.2, 0.3, 0.1), sat_frame)
    j, f = _add_link(model, j, pin.JointModelRY(), "arm6_j2",
                     pin.SE3(np.eye(3), np.array([0.0, -0.025, 0.14])),
                     3.5, (0.22, -0.02, 0.012), (0.005, 0.060, 0.058), (0.05, 0.1, -0.1), f)
    j, f = _add_link(model, j, pin.JointModelRY(), "arm6_j3",
                     pin.SE3(np.eye(3), np.array([0.45, 0.02, 0.0])),
                     2.2, (0.19, 0.012, -0.015), (0.003, 0.035, 0.034), (0.15, -0.1, 0.2), f)
    j, f = _add_link(model, j, pin.JointModelRX(), "arm6_j4",
                     pin.SE3(np.eye(3), np.array([0.40, 0.0, 0.015])),
                     0.9, (0.04, 0.008, -0.006), (0.0015, 0.0022, 0.0020), (0.3, 0.0, -0.2), f)
    j, f = _add_link(model, j, pin.JointModelRY(), "arm6_j5",
                     pin.SE3(np.eye(3), np.array([0.09, 0.0, 0.0])),
                     0.6, (0.035, -0.006, 0.005), (0.0009, 0.0011, 0.0010), (-0.2, 0.1, 0.3), f)
    j, f = _add_link(model, j, pin.JointModelRX(), "arm6_j6",
                     pin.SE3(np.eye(3), np.array([0.08, 0.0, 0.0])),
                     0.4, (0.03, 0.005, 0.007), (0.0006, 0.0007, 0.0005), (0.1, 0.2, 0.1), f)
    model.addBodyFrame("arm6_ee", j, pin.SE3(pin.rpy.rpyToMatrix(np.array([0.1, -0.2, 0.3])),
                                             np.array([0.10, 0.01, -0.005])), f)
    return sr.Robot(model)


def q3d_start(robot: sr.Robot, base_position=(0.1, -0.05, 0.02),
              base_rpy=(0.05, -0.08, 0.12)) -> np.ndarray:
    """The start configuration: :data:`Q3D_JOINTS` with a tilted, offset satellite."""
    return robot.configuration(base_position, pin.rpy.rpyToMatrix(np.array(base_rpy)),
                               Q3D_JOINTS)


def task_singular_values(robot: sr.Robot, q: np.ndarray) -> dict[str, np.ndarray]:
    """Singular values of the fixed-base task Jacobians at ``q``.

    ``arm3_ee`` position rows w.r.t. the arm3 joints, ``arm6_ee`` pose rows w.r.t. the arm6
    joints (LOCAL_WORLD_ALIGNED).
    """
    model, data = robot.model, robot.data
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    out = {}
    for arm, rows in (("arm3", slice(0, 3)), ("arm6", slice(0, 6))):
        info = next(a for a in robot.arms if a.name == arm)
        jac = pin.getFrameJacobian(model, data, model.getFrameId(f"{arm}_ee"), lwa)
        out[arm] = np.linalg.svd(jac[rows][:, list(info.v_indices)], compute_uv=False)
    return out


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` of two 3-vectors, bit for bit (the same products and differences).

    For the per-sample loops of the tests: ``np.cross`` costs ~50-130 µs a call on NumPy 2
    (its general axis handling), this ~5 µs.
    """
    a0, a1, a2 = np.asarray(a, dtype=float).tolist()
    b0, b1, b2 = np.asarray(b, dtype=float).tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def cumulative_simpson(y: np.ndarray, dt: float) -> np.ndarray:
    """∫_0^{t_k} y dt at every sample: Simpson at even k, plus a quadratic last panel at odd k."""
    out = np.zeros_like(y)
    for k in range(1, len(y)):
        if k % 2 == 0:
            out[k] = out[k - 2] + dt / 3.0 * (y[k - 2] + 4.0 * y[k - 1] + y[k])
        elif k == 1:
            out[k] = dt / 12.0 * (5.0 * y[0] + 8.0 * y[1] - y[2])
        else:
            out[k] = out[k - 1] + dt / 12.0 * (-y[k - 2] + 8.0 * y[k - 1] + 5.0 * y[k])
    return out


@pytest.fixture(scope="session")
def paper3_compared() -> dict[str, sr.Result]:
    """``sr.compare("paper-3", dt=0.01)``, computed once per test process.

    Read by the viewer, plot and edge-case tests (which only read it: do not modify the
    results or their arrays).
    """
    return sr.compare("paper-3", dt=0.01)


class _PaperRuns:
    """``sr.run(name, mode, dt=1e-3)`` of the built-in paper scenarios, each run on first use.

    ``runs[name, mode]``; one robot per scenario name (as each test built it before).
    """

    def __init__(self) -> None:
        self._robots: dict[str, sr.Robot] = {}
        self._results: dict[tuple[str, str], sr.Result] = {}

    def __getitem__(self, key: tuple[str, str]) -> sr.Result:
        if key not in self._results:
            name, mode = key
            if name not in self._robots:
                self._robots[name] = sr.load_robot("paper_dual_arm")
            self._results[key] = sr.run(name, mode, dt=1e-3, robot=self._robots[name])
        return self._results[key]


@pytest.fixture(scope="session")
def paper_runs_1ms() -> _PaperRuns:
    """The paper scenarios at their own dt = 1 ms, shared by ``runs/test_paper_scenarios.py``
    and the adaptive side of ``integrate/test_stepping.py`` (the same ``sr.run``; computed
    once per test process: the tests that use it are in the xdist group ``paper-1ms``, so
    that they run in one process). Read only: do not modify the results or their arrays.
    """
    return _PaperRuns()


@pytest.fixture
def robot3d() -> sr.Robot:
    """A fresh 3-D dual-arm robot (see :func:`build_3d_robot`)."""
    return build_3d_robot()


#: The repository's scripts folder.
SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


@pytest.fixture
def run_script(capfd: pytest.CaptureFixture[str],
               monkeypatch: pytest.MonkeyPatch) -> Callable[..., str]:
    """``run_script(NAME, *ARGS)``: ``python scripts/NAME ARGS`` in this process
    (``__main__``, ``sys.argv``, the scripts folder first on ``sys.path``; a fresh
    interpreter costs ~1.7 s of imports); its exit status must be 0; returns its stdout
    (file-descriptor level: its child processes' too)."""

    def run(name: str, *args: str) -> str:
        path = SCRIPTS / name
        monkeypatch.setattr(sys, "argv", [str(path), *args])
        monkeypatch.syspath_prepend(str(SCRIPTS))  # what `python scripts/NAME` puts first
        capfd.readouterr()
        try:
            runpy.run_path(str(path), run_name="__main__")
        except SystemExit as exc:
            assert exc.code in (0, None), \
                f"{name} exited with {exc.code}: {capfd.readouterr().err}"
        return capfd.readouterr().out

    return run


def cli_error(capfd: pytest.CaptureFixture[str], argv: list[str]) -> str:
    """Run the CLI, expect exit 2 and exactly one ``spacerobot: error: ...`` line; return it."""
    from spacerobot.cli import main

    capfd.readouterr()
    status = main(argv)
    err = capfd.readouterr().err
    assert status == 2, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("spacerobot: error: "), err
    return lines[0]


# -- scheduling over pytest-xdist workers ---------------------------------------------------
#: CPU seconds of the heaviest tests (per test, parametrised ones per case), measured on the
#: 2-core test machine. Only a hint for the order in which the work units go to the xdist
#: workers (heaviest first, so that no worker is left alone with a long test at the end); a
#: stale or missing entry costs some balance, never a test.
_COST = {
    "runs/test_accuracy.py::test_twenty_random_starts_keep_the_tolerance": 21,
    "runs/test_unstable_replay.py::test_the_remedy_named_holds_the_motion": 5,
    "runs/test_unstable_replay.py::test_stable_misses_are_not_called_unstable": 4,
    "runs/test_unstable_replay.py::test_an_unstable_open_loop_replay_is_named_with_its_remedy": 4,
    "model/test_arm_names.py::test_ur3_of_example_robot_data_is_refused_with_the_files_to_use": 4,
    "viz/test_plot_command.py::test_write_plots_takes_a_saved_folder_and_writes_every_figure_in"
    "_every_format": 17,
    "test_properties.py::test_generated_scenarios_run_or_fail_with_one_line": 22,
    "runs/test_batch.py::test_cli_scheduler_runs_on_a_dask_cluster": 12,
    "viz/test_viewer.py::test_shared_meshes_are_embedded_once": 9,
    "test_properties.py::test_generated_result_files_show_or_fail_with_one_line": 8,
    "viz/test_plot_command.py::test_plot_writes_every_figure_from_a_saved_compare_folder": 11,
    "runs/test_batch.py::test_process_pool_and_dask_give_the_same_summary": 5,
    "test_bad_inputs.py::test_planner_errors_name_the_scenario_file": 7,
    "physics/test_conservation_and_3d.py::test_3d_plan_considered_tracks_pose_and_momentum": 7,
    "motion/test_loads_profiles.py::test_torque_splines_follow_a_fine_plan_between_the_nodes": 5,
    "integrate/test_batched_runs.py::test_failing_runs_fail_alone_with_their_single_error": 10,
    "integrate/test_stepping.py::test_collapsing_steps_report_the_singular_arm": 7,
    "integrate/test_batched_runs.py::test_runs_are_grouped_by_trajectory_class_and_posture_tabl"
    "e": 5,
    "planning/test_redundancy.py::test_posture_objective_keeps_the_joints_near_the_rest_posture"
    "": 7,
    "viz/test_plots.py::test_cli_run_writes_plots_and_rejects_a_bad_format_before_running": 8,
    "test_errors.py::test_singular_line_out_of_reach": 3,
    "test_scripts.py::test_bench_html": 7,
    "motion/test_loads_profiles.py::test_step_loads_at_coarse_dt": 6,
    "integrate/test_batched_runs.py::test_batched_runs_equal_single_runs_paper_2": 5,
    "integrate/test_stepping.py::test_internal_steps_agree_with_fixed_steps": 5,
    "integrate/test_batched_runs.py::test_least_squares_and_unknown_jumps_equal_single_runs": 3,
    "runs/test_plant_control.py::test_without_mismatch_the_feedback_shrinks_with_the_tolerance": 5,
    "test_properties.py::test_generated_studies_run_or_fail_with_one_line": 5,
    "viz/test_plot_command.py::test_snapshots_of_a_3d_task_are_not_top_views": 1,
    "model/test_shipped_models.py::test_bench_versus_dof_runs": 5,
    "runs/test_batch.py::test_infeasible_runs_are_recorded_and_the_rest_finishes": 6,
    "runs/test_batch.py::test_resume_after_the_runner_is_killed": 4,
    "test_errors.py::test_singular_line_out_of_reach_any_dt": 3,
    "runs/test_diagnostics.py::test_a_near_singular_passage_is_reported": 2,
    "integrate/test_batched_runs.py::test_run_chunk_records_equal_single_runs": 3,
    "integrate/test_batched_runs.py::test_batched_redundant_arms_with_posture_equal_single_runs"
    "": 5,
    "integrate/test_batched_runs.py::test_a_failing_run_does_not_change_the_others_bits": 3,
    "integrate/test_batched_runs.py::test_run_many_groups_runs_by_robot_and_tasks": 2,
    "runs/test_accuracy.py::test_a_redundant_pose_task_keeps_its_tolerance": 4,
    "runs/test_replay_robot.py::test_a_heavier_link_in_a_urdf_equals_its_mass_scale": 2,
    "motion/test_loads_profiles.py::test_tumbling_start_momentum_is_h0_plus_integral_of_the_wre"
    "nch": 2,
    "runs/test_saturation_share.py::test_the_share_equals_a_count_of_the_clipped_commands": 4,
    "planning/test_ik_limits.py::test_compare_keeps_the_mode_that_succeeded": 4,
    "runs/test_paper_scenarios.py::test_base_residual_vanishes_when_momentum_considered": 4,
    "test_scripts.py::test_compare_commits_finds_a_commit_equal_to_itself": 5,
    "test_scripts.py::test_uncertain_paper3": 5,
    "viz/test_viewer.py::test_html_renders_in_headless_chromium": 1,
    "viz/test_viewer.py::test_cli_view_stops_its_server_on_signal": 5,
    "runs/test_batch.py::test_readme_batch_example_runs": 5,
    "model/test_shipped_models.py::test_momentum_considered_tracks": 4,
    "integrate/test_stepping.py::test_batched_runs_equal_single_runs": 2,
    "integrate/test_limits.py::test_a_run_stopped_on_a_limit_stops_alone_in_a_batch": 2,
    "integrate/test_limits.py::test_a_trajectory_function_cannot_end_or_hang_spacerobot": 3,
    "runs/test_plant_control.py::test_task_space_end_effector_errors_follow_the_second_order_law"
    "": 3,
    "integrate/test_limits.py::test_shipped_scenarios_stay_far_below_max_steps": 2,
    "runs/test_plant_control.py::test_a_torque_limit_below_the_planned_peak_is_not_executable": 4,
    "runs/test_replay_robot.py::test_a_builtin_name_works_and_gives_todays_bits": 3,
    "runs/test_accuracy.py::test_a_fixed_max_step_that_misses_warns_flags_or_stops": 3,
    "runs/test_plant_control.py::test_a_force_error_makes_the_replay_miss_in_proportion": 1,
    "runs/test_plant_control.py::test_a_bias_equals_the_same_extra_load": 1,
    "runs/test_paper_scenarios.py::test_considered_replay_tracks_to_0_01_mm": 3,
    "runs/test_plant_control.py::test_task_space_on_full_poses_without_mismatch_is_the_open_loo"
    "p_replay": 3,
    "test_scripts.py::test_bench_study": 4,
    "physics/test_conservation_and_3d.py::test_free_replay_conserves_momentum_and_energy": 2,
    "test_review_fixes.py::test_sigterm_stops_the_batch_and_its_workers": 3,
    "runs/test_batch.py::test_unexpected_exception_is_recorded_as_a_bug_and_rerun_on_resume": 2,
    "runs/test_batch.py::test_study_expands_grid_times_zip_with_values_applied": 3,
    "viz/test_viewer.py::test_live_viewer_api_binds_loopback_and_leaves_no_process": 3,
    "viz/test_meshes.py::test_decimation_of_a_cad_mesh_where_edge_collapse_stalls": 2,
    "cli/test_cli.py::test_compare_into_a_closed_pipe_keeps_both_results": 4,
    "test_scripts.py::test_bench_startup": 3,
    "test_startup.py::test_a_run_imports_no_scipy_trimesh_or_viewer": 3,
    "runs/test_batch_io.py::test_ctrl_c_during_batch_with_two_workers_is_one_line": 3,
    "runs/test_batch_io.py::test_two_batches_on_one_folder_the_second_is_refused": 3,
    "integrate/test_batched_runs.py::test_batched_fixed_steps_equal_single_runs": 2,
    "runs/test_study.py::test_mixed_study_with_a_late_bad_value_fails_as_the_full_way": 2,
    "integrate/test_stepping.py::test_replay_error_is_a_fair_share_of_its_tolerance": 2,
    "runs/test_plant_control.py::test_task_space_orientation_error_follows_the_second_order_law"
    "": 3,
    "integrate/test_stepping.py::test_a_segment_one_ulp_before_the_end": 1,
    "motion/test_trajectories_3d.py::test_spline_pose_and_function_position_are_tracked_by_the_"
    "replay": 2,
    "test_scripts.py::test_bench_batch": 1,
    "test_scripts.py::test_reproduce_paper": 1,
    "runs/test_batch.py::test_incomplete_last_record_is_dropped_and_rerun": 2,
    "runs/test_batch_io.py::test_sigkill_of_the_batch_leaves_no_worker_alive": 3,
    "runs/test_batch_io.py::test_ctrl_c_during_run_exits_130_without_traceback": 2,
    "test_errors.py::test_plan_leaving_joint_limits": 2,
    "test_edge_cases.py::test_robot_reused_between_scenarios_gives_the_same_results": 2,
    "runs/test_torque_jumps.py::test_the_jump_is_found_and_reported_once": 1,
    "runs/test_torque_jumps.py::test_the_same_load_as_a_step_profile_has_no_jump_line": 1,
    "runs/test_plant_control.py::test_a_torque_peak_between_samples_is_not_executable": 2,
    "integrate/test_stepping.py::test_a_jump_the_breakpoints_do_not_know_is_stepped_over": 1,
    "integrate/test_stepping.py::test_dense_configurations_match_a_fine_fixed_integration": 1,
    "test_edge_cases.py::test_partial_rotation_rows_track_the_angular_velocity_component": 1,
    "model/test_shipped_models.py::test_robot_script_runs": 1,
    "runs/test_batch_io.py::test_full_disk_with_two_workers_is_one_line": 1,
    "viz/test_viewer.py::test_run_and_compare_check_the_mesh_quality_before_running": 6,
    "viz/test_viewer.py::test_server_exits_when_its_viewer_is_killed": 3,
    "viz/test_viewer.py::test_cli_view_writes_html_of_a_compare_folder": 2,
    "cli/test_cli.py::test_compare_writes_both_modes": 2,
    "viz/test_viewer.py::test_html_is_self_contained_and_holds_the_motion": 2,
    "viz/test_plots.py::test_ee_error_lines_are_replay_minus_reference_in_mm": 2,
    "test_review_fixes.py::test_reserved_labels_and_resume_with_save_results": 2,
    "test_readme.py::test_python_example_runs": 2,
    "test_review_fixes.py::test_html_of_a_run_with_profile_and_body_loads": 2,
    "test_startup.py::test_public_names_load_on_use": 2,
    "runs/test_batch.py::test_run_hashes_are_the_same_in_another_process": 1,
    "viz/test_plot_command.py::test_log_error_plot_shows_both_modes_and_the_tolerance": 1,
    "cli/test_cli.py::test_console_script_error_is_one_line": 1,
    "test_bad_inputs.py::test_the_live_viewer_checks_host_as_well_as_origin": 1,
    "viz/test_viewer.py::test_mesh_visuals_are_embedded": 1,
    "runs/test_batch_io.py::test_full_disk_stops_the_study_and_resume_writes_every_missing_resu"
    "lt": 1,
    "test_layout.py::test_no_module_imports_a_private_name_of_another": 1,
    "viz/test_plot_command.py::test_condition_plot_draws_the_array_on_a_log_axis_with_the_thres"
    "hold": 1,
    "viz/test_plot_command.py::test_batch_plot_log_axes_and_labels_with_units": 1,
    "model/test_quirks.py::test_each_quirk_alone_loads_with_its_warning_plans_and_strict_refuse"
    "s": 1,
    "runs/test_batch.py::test_study_from_python_with_a_scenario_object": 1,
    "runs/test_batch_io.py::test_full_disk_while_appending_a_record": 1,
    "runs/test_batch_io.py::test_truncated_last_record_is_a_warning_and_its_run_is_run_again": 1,
    "cli/test_cli.py::test_run_prints_summary": 1,
    "runs/test_batch.py::test_random_samples_are_seeded_and_latin_hypercube_stratified": 1,
    "test_errors.py::test_bad_scenario_run": 1,
    "model/test_quirks.py::test_planar_only_robot_in_the_plane_has_the_torques_of_any_valid_com"
    "pletion": 1,
    "runs/test_batch_io.py::test_io_error_of_one_run_is_its_own_status_and_the_study_goes_on": 1,
    "model/test_quirks.py::test_massless_world_root_reports_the_satellite_pose": 1,
    "cli/test_cli.py::test_run_momentum_ignored_in_meta": 1,
    "runs/test_batch.py::test_batch_plot_shows_the_summary_numbers": 1,
    "runs/test_study.py::test_a_bad_sub_table_value_fails_as_the_full_way": 1,
    "runs/test_batch_io.py::test_stale_lock_of_a_dead_process_is_taken_over_with_a_warning": 1,
    "test_startup.py::test_loading_a_builtin_robot_imports_no_trimesh": 1,
    "cli/test_inspect.py::test_template_runs_as_written": 1,
    "viz/test_meshes.py::test_page_mesh_faces_point_outwards_under_any_scale": 1,
    "runs/test_batch_io.py::test_batches_starting_together_one_gets_the_lock": 1,
    "test_errors.py::test_singular_condition_limit": 1,
    "viz/test_plot_command.py::test_a_failed_write_leaves_the_folder_as_it_was": 1,
    "viz/test_plot_command.py::test_batch_plot_draws_one_distribution_per_hue_value": 1,
    "runs/test_study.py::test_fast_runs_are_those_of_the_full_way": 1,
    "viz/test_plot_command.py::test_a_condition_array_of_the_wrong_shape_is_one_line_error": 1,
    "viz/test_plot_command.py::test_batch_plot_says_the_points_a_log_axis_cannot_show": 1,
    "model/test_quirks.py::test_all_quirks_together_in_one_call_and_strict_lists_every_problem": 1,
    "viz/test_viewer.py::test_camera_frames_the_robot_and_the_paths": 1,
}
_DEFAULT_COST = 0.3  # most tests take well under a second


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """In an xdist worker: the work units heaviest first (an ``xdist_group`` is one unit, any
    other test a unit of its own; the order inside a unit is kept).

    ``--dist loadgroup --no-loadscope-reorder`` (pyproject.toml) hands the units out in this
    order, a few at a time, to whichever worker is free: the long ones start early and the
    short ones fill the gaps at the end. Every worker collects the same order (it depends
    on the collected items only).
    """
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return  # one process: the order does not matter
    root = config.rootpath / "tests"
    units: dict[tuple[str, str], list[float]] = {}  # unit -> [cost, first position]
    unit_of = []
    for k, item in enumerate(items):
        mark = item.get_closest_marker("xdist_group")
        unit = ("group", str(mark.args[0])) if mark and mark.args else ("test", item.nodeid)
        try:
            name = f"{item.path.relative_to(root).as_posix()}::{item.originalname}"
        except (AttributeError, ValueError):  # not a test function under tests/
            name = item.nodeid
        units.setdefault(unit, [0.0, float(k)])[0] += _COST.get(name, _DEFAULT_COST)
        unit_of.append(unit)
    order = sorted(range(len(items)), key=lambda k: (-units[unit_of[k]][0],
                                                     units[unit_of[k]][1], k))
    items[:] = [items[k] for k in order]

"""Results of a run: the arrays of the result-file contract, saving, loading, summaries.

``result.npz`` (a public contract, see the README) holds at least ``t, q, v, a, tau,
joint_names, ee_names, ee_desired, ee_planned, ee_simulated, q_simulated, momentum,
base_residual, meta``; spacerobot adds ``v_simulated``, ``momentum_simulated``,
``wrench``, ``task_axes``, ``ee_orientation_error`` and ``joint_units``. Saving is atomic:
a failed or interrupted save leaves no partial file behind.

The file is the archive ``np.savez_compressed`` writes (one ``KEY.npy`` member per array,
``np.load`` reads it), but only the members that compress well are deflated, at level 1
(:func:`write_npz`): the floats of a trajectory barely shrink (to ~2/3) and deflating them
took most of a run's saving time.
"""

from __future__ import annotations

import json
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ResultError
from .atomic import atomic_path, check_writable_target
from .contract import check_contract

#: Keys every result file has (the contract).
REQUIRED_KEYS = (
    "t", "q", "v", "a", "tau", "joint_names", "ee_names", "ee_desired", "ee_planned",
    "ee_simulated", "q_simulated", "momentum", "base_residual", "meta",
)
_AXIS_NAMES = ("x", "y", "z")
#: A member is deflated when the first :data:`_PROBE` bytes of its data deflate to at most
#: this fraction (constant or smooth arrays: ~0.01-0.4); it is stored otherwise (~0.65).
_DEFLATE_BELOW = 0.5
_PROBE = 16384


def write_npz(file: Any, **arrays: Any) -> None:
    """Write ``arrays`` to ``file`` (a path or a binary file) as an ``.npz`` archive.

    The archive of ``np.savez_compressed(file, **arrays)`` (``KEY.npy`` members, zip64),
    each member deflated at level 1 if it compresses well (see :data:`_DEFLATE_BELOW`),
    stored otherwise: ``np.load`` reads either.
    """
    with zipfile.ZipFile(file, mode="w", allowZip64=True) as archive:
        archive.compresslevel = 1
        for key, value in arrays.items():
            value = np.asanyarray(value)
            archive.compression = (zipfile.ZIP_DEFLATED if _compressible(value)
                                   else zipfile.ZIP_STORED)
            with archive.open(f"{key}.npy", mode="w", force_zip64=True) as member:
                np.lib.format.write_array(member, value, allow_pickle=True)


def _compressible(value: np.ndarray) -> bool:
    """Whether deflating ``value`` pays: a small array, or a sample that shrinks enough."""
    if value.dtype.hasobject or value.nbytes <= _PROBE:
        return True
    sample = value.reshape(-1)[: _PROBE // value.itemsize].tobytes()
    return len(zlib.compress(sample, 1)) <= _DEFLATE_BELOW * len(sample)


@dataclass
class Result:
    """One planned and replayed manoeuvre.

    Attributes:
        arrays: The result-file arrays by key (see module docstring).
        meta: Metadata: scenario, momentum mode, dt, versions.
    """

    arrays: dict[str, np.ndarray]
    meta: dict[str, Any] = field(default_factory=dict)

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(name)

    @property
    def mode(self) -> str:
        """Momentum mode of the plan."""
        return str(self.meta.get("momentum", "?"))

    # -- metrics -------------------------------------------------------------------------------
    def ee_error(self, which: str = "simulated") -> np.ndarray:
        """End-effector position error vs. the reference, (N, k, 3) [m].

        Args:
            which: ``"simulated"`` (the replay) or ``"planned"``.
        """
        return self.arrays[f"ee_{which}"] - self.arrays["ee_desired"]

    def max_ee_error(self, which: str = "simulated") -> np.ndarray:
        """Largest absolute error per end-effector and tracked linear axis, (k, 3) [m].

        Untracked axes are NaN.
        """
        err = np.abs(self.ee_error(which)).max(axis=0)
        axes = self.arrays["task_axes"]
        return np.where(axes[:, :3], err, np.nan)

    def summary(self) -> dict[str, Any]:
        """Key figures: tracking errors [mm], torques at start/end, final pose, residual."""
        names = [str(n) for n in self.arrays["ee_names"]]
        err = self.max_ee_error()
        rot = self.arrays["ee_orientation_error"]
        q_end = self.arrays["q"][-1]
        q_sim_end = self.arrays["q_simulated"][-1]
        out: dict[str, Any] = {
            "momentum": self.mode,
            "ee_error_mm": {
                name: {ax: float(err[i, j] * 1e3) for j, ax in enumerate(_AXIS_NAMES)
                       if np.isfinite(err[i, j])}
                for i, name in enumerate(names)
            },
            "ee_orientation_error_rad": {
                name: float(np.nanmax(rot[:, i])) for i, name in enumerate(names)
                if np.isfinite(rot[:, i]).any()
            },
            "tau_start": self.arrays["tau"][0].tolist(),
            "tau_end": self.arrays["tau"][-1].tolist(),
            "final_base_position": q_sim_end[:3].tolist(),
            "final_base_rpy": _rpy(q_sim_end[3:7]).tolist(),
            "final_base_position_planned": q_end[:3].tolist(),
            "final_base_rpy_planned": _rpy(q_end[3:7]).tolist(),
            "max_base_residual_force": float(np.abs(self.arrays["base_residual"][:, :3]).max()),
            "max_base_residual_moment": float(np.abs(self.arrays["base_residual"][:, 3:]).max()),
            "accuracy": dict(self.meta.get("accuracy") or {}),
            "diagnostics": dict(self.meta.get("diagnostics") or {}),
        }
        return out

    # -- files ---------------------------------------------------------------------------------
    def save(self, out_dir: str | Path) -> Path:
        """Write ``out_dir/result.npz`` atomically and return its path."""
        if self.meta.get("outputs") == "summary":
            raise ResultError("a summary-only result (outputs='summary') cannot be saved; "
                              "run with outputs='all'")
        out_dir = check_writable_target(out_dir, kind="folder", error=ResultError)
        try:
            out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ResultError(f"{out_dir}: cannot create the folder ({exc.strerror or exc})") \
                from exc
        target = out_dir / "result.npz"
        payload = dict(self.arrays)
        payload["meta"] = np.array(json.dumps(self.meta))
        with atomic_path(target, error=ResultError) as tmp, open(tmp, "xb") as fh:
            write_npz(fh, **payload)
        return target

    @classmethod
    def load(cls, path: str | Path) -> Result:
        """Read a result file written by :meth:`save`.

        Raises:
            ResultError: If the file is missing, is not an npz archive, lacks a key, or
                breaks the contract (:func:`check_contract`: shapes, dtypes, values, meta).
        """
        path = Path(path)
        if path.is_dir():
            path = path / "result.npz"
        if not path.is_file():
            raise ResultError(f"{path}: result file not found")
        if not zipfile.is_zipfile(path):  # (np.load would speak of pickled data)
            raise ResultError(f"{path}: not a spacerobot result file (not an .npz archive)")
        try:
            npz = np.load(path, allow_pickle=False)
            if not isinstance(npz, np.lib.npyio.NpzFile):
                raise ResultError(f"{path}: not a spacerobot result file (a single array, "
                                  "not an .npz archive)")
            with npz:
                arrays = {k: npz[k] for k in npz.files}
        except (zipfile.BadZipFile, ValueError, OSError, EOFError) as exc:
            detail = " ".join(str(exc).split()) or type(exc).__name__
            raise ResultError(f"{path}: not a spacerobot result file ({detail})") from exc
        missing = [k for k in REQUIRED_KEYS if k not in arrays]
        if missing:
            raise ResultError(
                f"{path}: not a spacerobot result, missing keys: {', '.join(missing)}"
            )
        raw = arrays.pop("meta")
        if not (isinstance(raw, np.ndarray) and raw.ndim == 0 and raw.dtype.kind == "U"):
            raise ResultError(f"{path}: key 'meta': expected a JSON string, got an array of "
                              f"dtype {raw.dtype} and shape {raw.shape}")
        try:
            meta = json.loads(str(raw))
        except (json.JSONDecodeError, RecursionError) as exc:
            detail = str(exc) if isinstance(exc, json.JSONDecodeError) else "nested too deeply"
            raise ResultError(f"{path}: key 'meta' is not JSON ({detail})") from exc
        if not isinstance(meta, dict):
            raise ResultError(f"{path}: key 'meta' is not a JSON object")
        check_contract(arrays, meta, str(path))
        return cls(arrays=arrays, meta=meta)


def _rpy(quat_xyzw: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    return pin.rpy.matrixToRpy(pin.Quaternion(np.asarray(quat_xyzw, float)).matrix())


def format_summary(results: dict[str, Result]) -> str:
    """A plain-text table comparing results (e.g. the two momentum modes)."""
    modes = list(results)
    first = results[modes[0]]
    sums = {m: r.summary() for m, r in results.items()}
    col = 16
    lines = []
    header = f"{'':38s}" + "".join(f"{m:>{col}s}" for m in modes)
    lines.append(header)
    lines.append("-" * len(header))

    def row(label: str, values: list[str]) -> None:
        # (a value as wide as its column still gets a space before it)
        lines.append(f"{label:38s}" + "".join(f" {v:>{col - 1}s}" for v in values))

    for name in [str(n) for n in first.arrays["ee_names"]]:
        for ax in _AXIS_NAMES:
            if ax in sums[modes[0]]["ee_error_mm"].get(name, {}):
                row(f"max |error| {name} {ax} [mm]",
                    [f"{sums[m]['ee_error_mm'][name][ax]:.4g}" for m in modes])
        if name in sums[modes[0]]["ee_orientation_error_rad"]:
            row(f"max orientation error {name} [rad]",
                [f"{sums[m]['ee_orientation_error_rad'][name]:.3g}" for m in modes])
    joint_names = [str(n) for n in first.arrays["joint_names"]]
    units = [str(u) for u in first.arrays.get("joint_units", ["N·m"] * len(joint_names))]
    for when in ("start", "end"):
        for j, jn in enumerate(joint_names):
            row(f"tau {when} {jn} [{units[j]}]",
                [f"{sums[m][f'tau_{when}'][j]:.5f}" for m in modes])
    diagnostics = {m: sums[m]["diagnostics"] for m in modes}
    if all(diagnostics.values()):  # (results saved before these figures have none)
        for j, jn in enumerate(joint_names):
            row(f"peak |tau| {jn} [{units[j]}] at t [s]",
                [f"{diagnostics[m]['tau_peak'][jn][0]:.4g} @ "
                 f"{diagnostics[m]['tau_peak'][jn][1]:.4g}" for m in modes])
        row("largest condition number", [f"{diagnostics[m]['condition_max']:.4g}"
                                         for m in modes])
        row("  at t [s]", [_figure(diagnostics[m]["condition_time"]) for m in modes])
        row("  closest end-effector", [str(diagnostics[m]["condition_task"]) for m in modes])
        for what in ("plan", "replay"):
            row(f"{what} steps (rejected)",
                [f"{diagnostics[m][f'{what}_steps']} ({diagnostics[m][f'{what}_rejected']})"
                 for m in modes])
    for j, ax in enumerate(("x", "y", "z")):
        row(f"final satellite {ax} (replay) [m]",
            [f"{sums[m]['final_base_position'][j]:.5f}" for m in modes])
    for j, ax in enumerate(("roll", "pitch", "yaw")):
        row(f"final satellite {ax} (replay) [rad]",
            [f"{sums[m]['final_base_rpy'][j]:.5f}" for m in modes])
    row("max base residual force [N]", [f"{sums[m]['max_base_residual_force']:.3g}" for m in modes])
    row("max base residual moment [N·m]",
        [f"{sums[m]['max_base_residual_moment']:.3g}" for m in modes])
    execs = {m: results[m].meta.get("executability") for m in modes}
    if all(execs.values()):  # (results saved before the check have none)
        row("executable (effort, velocity limits)",
            ["yes" if execs[m]["executable"] else f"no ({len(execs[m]['violations'])})"
             for m in modes])
        row("largest |value| / limit", [_figure(execs[m].get("worst_ratio")) for m in modes])
    feedback = {m: results[m].arrays.get("tau_feedback") for m in modes}
    if any(f is not None for f in feedback.values()):
        row("peak |tau feedback| [N·m or N]",
            [_figure(None if feedback[m] is None or not len(feedback[m])
                     else float(np.abs(feedback[m]).max())) for m in modes])
    accuracy = {m: sums[m]["accuracy"] for m in modes}
    if any(accuracy.values()):  # (results saved before the check have none)
        row("plan deviation [m]", [_figure(accuracy[m].get("plan_deviation")) for m in modes])
        row("replay error (tracked axes) [m]",
            [_figure(accuracy[m].get("replay_error"))
             + (" tracking" if accuracy[m].get("replay_checked") is False else "")
             for m in modes])
        row("tolerance [m]", [_figure(accuracy[m].get("tolerance")) for m in modes])
        row("accuracy", [_status(accuracy[m]) for m in modes])
        for m in modes:
            if accuracy[m].get("replay_checked") is False:
                lines.append(f"* momentum {m}: the replay's plant differs from the plan "
                             "([replay]): its error is a tracking error, not held to the "
                             "tolerance; the accuracy is the plan's")
            if accuracy[m].get("refined_from") is not None:
                lines.append(f"* momentum {m}: re-run with max_step = "
                             f"{accuracy[m]['max_step']:.3g} s (the tolerance was missed with "
                             f"{accuracy[m]['refined_from']:.3g} s)")
            if accuracy[m].get("status") == "exceeded":
                growth = accuracy[m].get("replay_growth")
                unstable = (f": the open-loop replay is unstable (its error grows tenfold "
                            f"every {growth['tenfold']:.3g} s)" if growth else "")
                lines.append(f"warning: momentum {m}: the tolerance is exceeded by "
                             f"{accuracy[m]['exceeded_by']:.3g}x{unstable}")
    if all(execs.values()):
        from .executability import executability_lines

        notes = executability_lines({"unlimited": execs[modes[0]].get("unlimited", {})})
        lines.extend(notes)
        for m in modes:
            found = executability_lines({"violations": execs[m]["violations"]})
            if found:
                lines.append(f"not executable: momentum {m}:")
                lines.extend(found)
    return "\n".join(lines)


def _figure(value: float | None) -> str:
    return "-" if value is None else f"{value:.3g}"


def _status(acc: dict) -> str:
    """``met``, ``exceeded 2.7x`` or ``unchecked``, then ``(plan)`` and ``*``.

    ``(plan)``: only the plan is held to the tolerance (a replay on another plant);
    ``*``: after smaller steps.
    """
    status = str(acc.get("status", "-")).split(" ")[0]
    if status == "exceeded":
        status = f"exceeded {acc['exceeded_by']:.3g}x"
    plan_only = " (plan)" if acc.get("replay_checked") is False else ""
    return status + plan_only + ("*" if acc.get("refined_from") is not None else "")

"""Batch runner: the runs of a :class:`~spacerobot.runs.study.Study` on any executor.

The unit of work is a *chunk* of runs executed by :func:`run_chunk` (one top-level
function, so any ``concurrent.futures.Executor`` — a process pool, a Dask
``Client.get_executor()`` — can run it). The runner records every finished run at once as
one JSON line in ``OUT/runs.jsonl`` (appended and flushed to disk), and rebuilds the
summary table from those records (``OUT/summary.csv``, and ``OUT/summary.parquet`` when
pyarrow is installed; both written atomically). An interrupted study loses no finished
run; :func:`run_study` with ``resume=True`` skips the runs already recorded (by their
scenario hash) and the summary holds every run of the study exactly once.

A run that fails with a :class:`SpaceRobotError` (singular task, unreachable start,
non-finite numbers, joint limits) is recorded with status ``failed``, its error type and
message, and the study goes on. A run whose result file cannot be written (``ENOSPC``,
``EACCES``, ...) is recorded with status ``io-error`` (``error_type`` is the OS error's
code, ``error`` names the path); a full disk (``ENOSPC``, ``EDQUOT``) stops the study at
once (:class:`BatchError`). Any other exception is recorded with status ``error``, its
type, message and traceback: it is a bug, not a property of the scenario, and
:class:`BatchReport` counts it separately (``spacerobot batch`` exits with status 3);
``resume=True`` runs ``io-error`` and ``error`` runs again.

One study at a time writes an output folder: :func:`run_study` holds its lock
(:mod:`spacerobot.runs.lock`). The records are checked on reading: a damaged line is an
error naming the file and the line; an incomplete last line (a runner killed while writing
it) is dropped with a warning, and its run is run again.
"""

from __future__ import annotations

import asyncio
import contextlib
import errno
import io
import json
import math
import os
import sys
import time
import traceback
import warnings
from collections.abc import Iterator, Sequence
from concurrent.futures import Executor, Future, as_completed
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import BatchError, ResultError, SpaceRobotError, SpaceRobotWarning
from .atomic import atomic_path, check_writable_target, remove_temporaries, write_text_atomic
from .lock import folder_lock
from .metrics import result_metrics
from .study import RunSpec, Study, canonical_json

RUNS_FILE = "runs.jsonl"
SUMMARY_CSV = "summary.csv"
SUMMARY_PARQUET = "summary.parquet"
STUDY_FILE = "study.json"
RESULTS_DIR = "runs"
#: Run statuses: finished with a result, failed with a spacerobot error, its result could not
#: be written (an OS error), unexpected exception.
STATUSES = ("ok", "failed", "io-error", "error")
#: Statuses of the runs that ``resume`` does not run again.
DONE = ("ok", "failed")
#: OS error codes that mean "the disk is full": the study stops.
DISK_FULL = ("ENOSPC", "EDQUOT")
_HEAD = ("run", "hash")
_STATUS_COLUMNS = ("status", "error_type", "error", "wall_s")


# -- one chunk of runs (what a worker executes) -----------------------------------------------
def run_chunk(specs: Sequence[RunSpec], save_dir: str | None = None) -> list[dict[str, Any]]:
    """Run a chunk of runs and return one record per run.

    This is the unit of work sent to an executor. The runs go through
    :func:`spacerobot.runs.pipeline.run_many`: those that share a robot and tasks (a sweep over
    loads, modes, initial momenta, ...) are advanced together in lock-step, each with the
    result a single :func:`~spacerobot.runs.pipeline.run` gives. The runs of a process share one
    :class:`~spacerobot.runs.pipeline.RunCache` (each robot is loaded and each start solved once
    per worker). A failing run gives a record with its error, never an exception.

    Args:
        specs: The runs.
        save_dir: When given, each successful run's ``result.npz`` is written to
            ``save_dir/runs/HASH16/`` (on the worker's file system).
    """
    global _CACHE
    from .pipeline import RunCache, run_many

    if _CACHE is None:
        _CACHE = RunCache()  # this process's runs share loaded robots and solved starts
    start = time.perf_counter()
    built: list[Any] = []
    for spec in specs:
        try:
            built.append(spec.build())
        except Exception as exc:
            built.append(exc)
    todo = [k for k, b in enumerate(built) if not isinstance(b, BaseException)]
    try:
        results = dict(zip(todo, run_many([built[k] for k in todo], cache=_CACHE,
                                          outputs="all" if save_dir is not None else "summary")))
    except Exception as exc:  # a bug of the batch path: every run of the chunk records it
        results = {k: exc for k in todo}
    # runs advanced together share their time: each gets an equal part of the chunk's
    wall = (time.perf_counter() - start) / max(1, len(specs))
    records = []
    for k, spec in enumerate(specs):
        outcome = results.get(k, built[k])
        records.append(_record(spec, outcome, save_dir, wall))
    return records


_CACHE: Any = None


def _record(spec: RunSpec, outcome: Any, save_dir: str | None, wall: float) -> dict[str, Any]:
    """The record of one run from its result or the exception that stopped it."""
    record: dict[str, Any] = {
        "run": spec.index, "hash": spec.hash, "values": spec.values, "status": "ok",
        "error_type": None, "error": None, "metrics": {}, "result_file": None,
    }
    try:
        if isinstance(outcome, BaseException):
            raise outcome
        record["metrics"] = result_metrics(outcome)
        if save_dir is not None:
            _save(record, outcome, Path(save_dir), Path(RESULTS_DIR) / spec.hash[:16])
    except SpaceRobotError as exc:
        record.update(status="failed", error_type=type(exc).__name__, error=str(exc))
    except Exception as exc:  # a bug: recorded, counted and reported, never hidden
        record.update(status="error", error_type=type(exc).__name__,
                      error=" ".join(str(exc).split()) or type(exc).__name__,
                      traceback=traceback.format_exc())
    record["wall_s"] = wall
    return record


def _save(record: dict[str, Any], result: Any, save_dir: Path, relative: Path) -> None:
    """Write a run's ``result.npz``; on an OS error, mark its record ``io-error``."""
    try:
        remove_temporaries(save_dir / relative / "result.npz")  # of a killed earlier attempt
        result.save(save_dir / relative)
    except (OSError, ResultError) as exc:
        cause = exc if isinstance(exc, OSError) else exc.__cause__
        code = (errno.errorcode.get(cause.errno, "OSError")
                if isinstance(cause, OSError) and cause.errno else type(exc).__name__)
        message = str(exc) if isinstance(exc, SpaceRobotError) else \
            f"{cause.filename or save_dir / relative}: {cause.strerror or cause}"
        record.update(status="io-error", error_type=code, error=" ".join(message.split()))
        with contextlib.suppress(OSError):  # the run's folder, if it stayed empty
            (save_dir / relative).rmdir()
        return
    record["result_file"] = str(relative / "result.npz")


# -- records and summary ----------------------------------------------------------------------
@dataclass
class BatchReport:
    """What a batch run did.

    Attributes:
        out_dir: The output folder.
        total: Runs in the study.
        skipped: Runs already recorded before this call (``resume``).
        ran: Runs executed by this call.
        ok: Runs of the study that finished (all recorded ones).
        failed: Runs that failed with a spacerobot error.
        errors: Runs that raised an unexpected exception (a bug).
        dropped_partial_line: Whether an incomplete last record (a run killed while its
            line was written) was removed from ``runs.jsonl``.
        summary: The summary CSV.
        parquet: The summary Parquet file, or ``None`` without pyarrow.
        io_errors: Runs whose result file could not be written (status ``io-error``).
        first_io_error: The error of the first of them (path and OS error), or ``None``.
    """

    out_dir: Path
    total: int
    skipped: int
    ran: int
    ok: int
    failed: int
    errors: int
    dropped_partial_line: bool
    summary: Path
    parquet: Path | None
    io_errors: int = 0
    first_io_error: str | None = None

    @property
    def exit_status(self) -> int:
        """0 all ok, 1 some failed, 2 some results not written, 3 some unexpected errors."""
        return 3 if self.errors else 2 if self.io_errors else (1 if self.failed else 0)


def read_records(out_dir: str | Path, repair: bool = False) -> tuple[dict[str, dict], bool]:
    """The records of ``out_dir/runs.jsonl`` by run hash (the last record of a hash wins).

    Args:
        out_dir: The study's output folder.
        repair: Cut an incomplete last line (left by a runner killed while writing it)
            off the file; without it such a line is only ignored.

    Returns:
        The records and whether an incomplete last line was found.

    Raises:
        BatchError: If a complete line is not a valid record (the message names the line
            and what is wrong), or the file cannot be read or repaired.
    """
    path = Path(out_dir) / RUNS_FILE
    if not path.is_file():
        return {}, False
    try:
        data = path.read_bytes()
        cut = data.rfind(b"\n") + 1
        partial = cut < len(data)
        if partial and repair:
            with open(path, "r+b") as fh:
                fh.truncate(cut)
    except OSError as exc:
        raise BatchError(f"{path}: cannot {'repair' if repair else 'read'} the records "
                         f"({exc.strerror or exc})") from exc
    records: dict[str, dict] = {}
    for n, line in enumerate(data[:cut].splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            reason = exc.msg if isinstance(exc, json.JSONDecodeError) else "not UTF-8"
            raise BatchError(f"{path}: line {n} is not valid JSON ({reason}); the file is "
                             "damaged: remove that line to resume") from None
        problem = _record_problem(record)
        if problem:
            raise BatchError(f"{path}: line {n} is not a spacerobot run record: {problem}; "
                             "the file is damaged: remove that line to resume")
        records[record["hash"]] = record
    return records, partial


_RECORD_FIELDS: dict[str, tuple[type, ...]] = {
    "run": (int,), "values": (dict,), "error_type": (str, type(None)),
    "error": (str, type(None)), "result_file": (str, type(None)), "wall_s": (int, float),
}


def _record_problem(record: Any) -> str:
    """What is wrong with a parsed line of runs.jsonl ('' for a valid record)."""
    if not isinstance(record, dict):
        return f"a JSON {type(record).__name__}, not a table"
    if not isinstance(record.get("hash"), str) or not record["hash"]:
        return "'hash' is missing or not a string"
    if record.get("status") not in STATUSES:
        return (f"unknown status {record.get('status')!r} (valid: "
                f"{', '.join(STATUSES)})")
    metrics = record.get("metrics")
    if not isinstance(metrics, dict):
        return f"'metrics' is not a table (got {type(metrics).__name__})"
    for key, value in metrics.items():
        if value is not None and (isinstance(value, bool)
                                  or not isinstance(value, (int, float))):
            return f"metric {key!r} is not a number (got {type(value).__name__})"
    for key, kinds in _RECORD_FIELDS.items():
        if key in record and (isinstance(record[key], bool) or not isinstance(record[key], kinds)):
            return f"{key!r} has the wrong type ({type(record[key]).__name__})"
    return ""


def summary_rows(study: Study, records: dict[str, dict]) -> tuple[list[str], list[dict]]:
    """Columns and rows of the summary: one row per recorded run, in study order."""
    metric_columns: dict[str, None] = {}
    rows = []
    saved = False
    for spec in study.runs:
        record = records.get(spec.hash)
        if record is None:
            continue
        row: dict[str, Any] = {"run": spec.index, "hash": spec.hash, **spec.values}
        for key in _STATUS_COLUMNS:
            row[key] = record.get(key)
        for key, value in record.get("metrics", {}).items():
            metric_columns.setdefault(key, None)
            row[key] = value
        row["result_file"] = record.get("result_file")
        saved = saved or row["result_file"] is not None
        rows.append(row)
    columns = [*_HEAD, *study.labels, *_STATUS_COLUMNS, *metric_columns]
    if saved:
        columns.append("result_file")
    return columns, rows


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, (list, dict)):
        return canonical_json(value)
    if isinstance(value, float):
        return repr(value)
    return str(value)


def write_summary(out_dir: str | Path, study: Study,
                  records: dict[str, dict]) -> tuple[Path, Path | None]:
    """Write ``summary.csv`` (and ``summary.parquet`` if pyarrow is installed) atomically.

    List values are written as JSON; a failed run's metric cells are empty.
    """
    import csv

    out_dir = Path(out_dir)
    columns, rows = summary_rows(study, records)

    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row.get(c)) for c in columns])
    csv_path = write_text_atomic(out_dir / SUMMARY_CSV, text.getvalue(), newline="",
                                 error=BatchError)
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return csv_path, None
    table = {}
    for column in columns:
        values = [row.get(column) for row in rows]
        present = [v for v in values if v is not None]
        if present and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                           for v in present):
            kind = pa.int64() if column == "run" else pa.float64()
            table[column] = pa.array(values, type=kind)
        else:
            table[column] = pa.array([None if v is None else _cell(v) for v in values],
                                     type=pa.string())
    parquet_path = out_dir / SUMMARY_PARQUET
    with atomic_path(parquet_path, error=BatchError) as tmp, open(tmp, "xb") as fh:
        pq.write_table(pa.table(table), fh)
    return csv_path, parquet_path


def load_summary(out_dir: str | Path) -> tuple[list[str], list[dict[str, str]]]:
    """Columns and rows (cells as text) of ``out_dir/summary.csv``.

    Raises:
        BatchError: If the folder has no summary.
    """
    import csv

    path = Path(out_dir) / SUMMARY_CSV
    if not path.is_file():
        raise BatchError(f"{path}: no study summary here (run a study into {out_dir} first)")
    with open(path, encoding="utf-8", newline="") as fh:
        reader = csv.DictReader(fh)
        rows = list(reader)
        return list(reader.fieldnames or []), rows


def _write_all(fd: int, data: bytes, done: list[int]) -> None:
    """Write all of ``data`` to the file descriptor ``fd``; ``done[0]``: bytes written."""
    view = memoryview(data)
    while view:
        count = os.write(fd, view)
        done[0] += count
        view = view[count:]


class _Recorder:
    """Appends records to runs.jsonl as they arrive and keeps the summary current.

    The records of a chunk go out in one write and are synced to disk; a write that fails or
    is interrupted half-way is cut off again (no partial line stays behind); a failed one is
    a :class:`BatchError` naming the file.
    """

    def __init__(self, out_dir: Path, study: Study, records: dict[str, dict],
                 every: float = 2.0) -> None:
        self.out_dir = out_dir
        self.path = out_dir / RUNS_FILE
        self.study = study
        self.records = records
        self.every = every
        self.last = 0.0
        try:
            self.fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
        except OSError as exc:
            raise BatchError(f"{self.path}: cannot open the records for writing "
                             f"({exc.strerror or exc})") from exc

    def add(self, records: Sequence[dict]) -> None:
        data = "".join(json.dumps(r, ensure_ascii=False) + "\n" for r in records).encode()
        done = [0]
        try:
            size = os.fstat(self.fd).st_size
            try:
                _write_all(self.fd, data, done)
                os.fsync(self.fd)
            except BaseException as exc:
                if isinstance(exc, OSError) or done[0] < len(data):
                    with contextlib.suppress(OSError):  # no half line: resume runs them again
                        os.ftruncate(self.fd, size)
                raise
        except OSError as exc:
            raise BatchError(f"{self.path}: cannot append {len(records)} records "
                             f"({exc.strerror or exc}); they are run again on resume=True")\
                from exc
        for record in records:
            self.records[record["hash"]] = record
        if time.monotonic() - self.last >= self.every:
            self.flush()

    def flush(self) -> tuple[Path, Path | None]:
        self.last = time.monotonic()
        return write_summary(self.out_dir, self.study, self.records)

    def close(self) -> None:
        with contextlib.suppress(OSError):
            os.close(self.fd)


#: Most runs in one chunk (runs of a chunk that share a robot are advanced together).
MAX_CHUNK = 64


def default_chunk_size(n_runs: int, workers: int = 1) -> int:
    """Runs per chunk: two chunks per worker, at most :data:`MAX_CHUNK` runs each.

    Large chunks let the runs of a sweep advance together (the Python work of a step is
    shared); two per worker keep the workers busy to the end.
    """
    return max(1, min(MAX_CHUNK, math.ceil(n_runs / (2 * max(1, workers)))))


def _cores() -> int:
    """The usable cores of this process."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover (macOS, Windows)
        return os.cpu_count() or 1


def _workers(executor: Executor) -> int:
    """Number of workers of an executor (its pool size, else the usable cores)."""
    count = getattr(executor, "_max_workers", None)
    return count if isinstance(count, int) and count > 0 else _cores()


def _prepare(out_dir: Path) -> None:
    check_writable_target(out_dir, kind="folder", error=BatchError)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BatchError(f"output folder {out_dir}: cannot create the folder "
                         f"({exc.strerror or exc})") from exc


def _study_json(study: Study) -> dict[str, Any]:
    return {
        "name": study.name, "description": study.description, "source": study.source,
        "swept": study.labels,
        "axes": [{"section": a.section, "key": a.key, "label": a.label, "apply": a.apply}
                 for a in study.axes],
        "runs": [{"run": r.index, "hash": r.hash, "values": r.values} for r in study.runs],
        "base": study.base,
    }


def _study_text(study: Study) -> str:
    """``study.json``: indented, its runs last and one per line.

    (``json`` writes an indented list in Python, one line in C: for 100 000 runs 6.4 s
    against 2.5 s of CPU on a loaded machine.)
    """
    data = _study_json(study)
    runs = data.pop("runs")
    head = json.dumps(data, indent=1)
    lines = ",\n".join(f"  {json.dumps(run)}" for run in runs)
    return f'{head[:-2]},\n "runs": [\n{lines}\n ]\n}}\n'


def run_study(study: Study, out_dir: str | Path, executor: Executor | None = None, *,
              resume: bool = False, save_results: bool = False, chunk_size: int | None = None,
              progress: bool | None = None) -> BatchReport:
    """Run a study and record it in ``out_dir``.

    Args:
        study: The study (:func:`spacerobot.runs.study.load_study`).
        out_dir: Output folder: ``runs.jsonl``, ``summary.csv`` (+ ``summary.parquet``),
            ``study.json``, and ``runs/HASH16/result.npz`` with ``save_results``. With a
            remote executor, ``save_results`` writes on the workers' file systems (use a
            shared folder).
        executor: Any ``concurrent.futures.Executor``; ``None`` runs in this process.
        resume: Continue a study in ``out_dir``: runs recorded as ``ok`` or ``failed`` are
            skipped, runs recorded as ``io-error`` or ``error`` are run again.
        save_results: Also write each run's ``result.npz``.
        chunk_size: Runs per unit of work (default :func:`default_chunk_size`); the runs of a
            chunk that share a robot and tasks are advanced together.
        progress: Show a progress bar (tqdm) on stderr; default: when stderr is a terminal.

    Raises:
        BatchError: If another batch holds ``out_dir`` (its lock names the PID), ``out_dir``
            holds another study's records (or holds records without ``resume``), a record
            is damaged, the disk is full, a record cannot be written, or the executor fails
            (finished runs stay recorded).
    """
    out_dir = Path(out_dir)
    _prepare(out_dir)
    with folder_lock(out_dir):
        return _run_locked(study, out_dir, executor, resume, save_results, chunk_size,
                           progress)


def _run_locked(study: Study, out_dir: Path, executor: Executor | None, resume: bool,
                save_results: bool, chunk_size: int | None,
                progress: bool | None) -> BatchReport:
    """:func:`run_study` in its locked output folder."""
    if (out_dir / RUNS_FILE).exists() and not resume:
        raise BatchError(f"output folder {out_dir}: already holds study results ({RUNS_FILE}); "
                         "pass resume=True to continue that study, or choose another folder")
    for name in (STUDY_FILE, SUMMARY_CSV, SUMMARY_PARQUET):  # left by a batch killed
        remove_temporaries(out_dir / name)                      # while it wrote them
    records, partial = read_records(out_dir, repair=True)
    if partial:
        warnings.warn(f"{out_dir / RUNS_FILE}: dropped an incomplete last line (a batch "
                      "stopped while writing it); its run is run again", SpaceRobotWarning,
                      stacklevel=3)
    known = {spec.hash for spec in study.runs}
    foreign = [h for h in records if h not in known]
    if foreign:
        raise BatchError(f"{out_dir / RUNS_FILE}: {len(foreign)} recorded runs are not in "
                         f"this study ({study.source}; the study changed?); use another output "
                         "folder")
    done = {h for h, rec in records.items() if rec["status"] in DONE}
    if save_results:
        unsaved = sum(rec["status"] == "ok" and not rec.get("result_file")
                      for rec in records.values())
        if unsaved:
            raise BatchError(f"output folder {out_dir}: {unsaved} recorded runs have no saved "
                             "result (recorded without save_results=True); resume without "
                             "save_results=True, or run into a new folder")
    todo = [spec for spec in study.runs if spec.hash not in done]
    if chunk_size is not None and (chunk_size < 1 or isinstance(chunk_size, bool)):
        raise BatchError(f"chunk size must be ≥ 1, got {chunk_size}")
    recorder = _Recorder(out_dir, study, records)  # first: unwritable records change nothing
    try:
        return _run_todo(study, out_dir, executor, todo, records, partial, recorder,
                         save_results, chunk_size, progress)
    finally:
        recorder.close()


def _run_todo(study: Study, out_dir: Path, executor: Executor | None, todo: list[RunSpec],
              records: dict[str, dict], partial: bool, recorder: _Recorder,
              save_results: bool, chunk_size: int | None,
              progress: bool | None) -> BatchReport:
    """Run the runs ``todo`` of a study and record them with ``recorder``."""
    write_text_atomic(out_dir / STUDY_FILE, _study_text(study), newline="", error=BatchError)
    size = chunk_size or default_chunk_size(
        len(todo), _workers(executor) if executor is not None else 1)
    chunks = [todo[i:i + size] for i in range(0, len(todo), size)]
    save = str(out_dir.resolve()) if save_results else None
    if progress is None:
        progress = sys.stderr.isatty()
    from tqdm import tqdm

    failures = ran = 0
    with tqdm(total=len(todo), desc=study.name, unit="run", file=sys.stderr,
              dynamic_ncols=True, disable=not progress) as bar:
        def take(rows: list[dict]) -> None:
            nonlocal failures, ran
            recorder.add(rows)
            ran += len(rows)
            failures += sum(row["status"] != "ok" for row in rows)
            bar.update(len(rows))
            if failures:
                bar.set_postfix_str(f"failed {failures}")
            full = next((row for row in rows if row["status"] == "io-error"
                         and row["error_type"] in DISK_FULL), None)
            if full is not None:  # no point in running the others
                raise BatchError(f"{full['error']}: the disk is full; stopped after {ran} of "
                                 f"{len(todo)} runs (the runs without a saved result are run "
                                 "again on resume=True once there is space)")

        futures: dict[Future, list[RunSpec]] = {}
        try:
            if executor is None:
                for chunk in chunks:
                    take(run_chunk(chunk, save))
            else:
                futures = {executor.submit(run_chunk, chunk, save): chunk for chunk in chunks}
                for future in as_completed(futures):
                    try:
                        rows = future.result()
                    except Exception as exc:
                        chunk = futures[future]
                        detail = " ".join(str(exc).split()) or type(exc).__name__
                        raise BatchError(
                            f"the executor failed on runs {chunk[0].index}-{chunk[-1].index}: "
                            f"{type(exc).__name__}: {detail}; finished runs are recorded in "
                            f"{out_dir / RUNS_FILE} (continue with resume=True)") from exc
                    take(rows)
        except BaseException:
            for future in futures:
                future.cancel()
            with contextlib.suppress(SpaceRobotError):  # the first error is the one to show
                recorder.flush()
            raise
        csv_path, parquet_path = recorder.flush()
    statuses = [records[s.hash]["status"] for s in study.runs if s.hash in records]
    io_errors = [records[s.hash]["error"] for s in study.runs
                 if records.get(s.hash, {}).get("status") == "io-error"]
    return BatchReport(out_dir=out_dir, total=len(study.runs),
                       skipped=len(study.runs) - len(todo), ran=len(todo),
                       ok=statuses.count("ok"), failed=statuses.count("failed"),
                       errors=statuses.count("error"), dropped_partial_line=partial,
                       summary=csv_path, parquet=parquet_path, io_errors=len(io_errors),
                       first_io_error=io_errors[0] if io_errors else None)


@contextmanager
def open_executor(workers: int | None = None, scheduler: str | None = None,
                  wait_for_workers: float = 60.0) -> Iterator[Executor | None]:
    """The executor of ``spacerobot batch``.

    Args:
        workers: Local worker processes (default: all cores); 1 runs in this process.
        scheduler: Address of a Dask distributed scheduler (``tcp://host:8786``); its
            workers run the study.
        wait_for_workers: How long to wait for a first Dask worker [s].

    Raises:
        BatchError: If dask.distributed is not installed, the scheduler cannot be reached,
            or no worker connects in time.
    """
    if scheduler is not None:
        try:
            from distributed import Client
        except ImportError:
            raise BatchError(f"scheduler {scheduler}: needs dask.distributed: "
                             "pip install 'spacerobot[batch]'") from None
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, asyncio.TimeoutError, ValueError) as exc:
            raise BatchError(f"scheduler {scheduler}: cannot connect "
                             f"({' '.join(str(exc).split()) or type(exc).__name__})") from None
        try:
            try:
                client.wait_for_workers(1, timeout=wait_for_workers)
            except (TimeoutError, asyncio.TimeoutError):  # separate classes on Python 3.10
                raise BatchError(f"scheduler {scheduler}: no worker connected within "
                                 f"{wait_for_workers:g} s; start one with "
                                 f"'dask worker {scheduler}'") from None
            executor = client.get_executor(pure=False)
            try:
                yield executor
            finally:
                executor.shutdown(wait=False)
        finally:
            client.close()
        return
    count = workers if workers is not None else _cores()
    if count < 1:
        raise BatchError(f"workers must be ≥ 1, got {count}")
    if count == 1:
        yield None
        return
    from .workers import process_pool

    pool = process_pool(count)  # the workers ignore Ctrl-C and die with this process
    try:
        yield pool
    except BaseException:
        # interrupted (Ctrl-C, SIGTERM) or failed: the runs in flight are not recorded
        # anyway; stop the workers now rather than leave them to finish (or to orphan)
        workers_now = list(getattr(pool, "_processes", {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in workers_now:
            if process.is_alive():
                process.terminate()
        for process in workers_now:
            process.join(timeout=5)
        raise
    pool.shutdown(wait=True)

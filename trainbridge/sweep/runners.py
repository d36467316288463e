"""Running a sweep's cases: on a local process pool or a Dask distributed cluster.

Both go through :func:`run_sweep`, which differs between them only in how a task reaches a
worker (:class:`LocalPool`, :class:`DaskPool`); every case runs :func:`run_case` there.

Resumability: a case is finished when its run folder ``DIR/cases/<case>`` holds a
``summary.json`` and a ``scenario.toml`` whose resolved tree hashes to the case's
:func:`~trainbridge.sweep.naming.scenario_sha256` (:func:`finished`).  The run folder is
written as a whole (:func:`trainbridge.io.atomic_dir`, via ``Results.write``), so a folder
with a summary.json is a complete run; the hash makes sure it is this case's run (a changed
base scenario, ``[set]`` or derived value reruns the case).  Nothing else is trusted, so a
sweep killed at any moment (SIGINT, SIGKILL, a dead worker) loses at most its cases in
flight, and the results table (rebuilt from the folders at every write) never holds a case
whose folder is not complete.
"""
from __future__ import annotations

import os
import signal
import sys
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from .naming import folder_scenario_sha256, resolved_tree
from .table import build_table, case_row, write_table

#: file names in a sweep's output folder
TABLE_FILE = "results.parquet"
SWEEP_FILE = "sweep.json"
CASES_DIR = "cases"
CASE_FILE = "case.json"
#: a case whose worker died this many times is reported failed (not retried again)
MAX_WORKER_DEATHS = 2
#: seconds between two writes of the results table while cases finish
TABLE_EVERY_S = 2.0


def case_folder(out: str | Path, case) -> Path:
    """Run folder of a case: ``out/cases/<case name>``."""
    return Path(out) / CASES_DIR / case.name


def finished(folder: str | Path, scenario_sha: str) -> bool:
    """True when ``folder`` holds a complete run of exactly this scenario: its scenario.toml
    hashes to ``scenario_sha`` (read and validated again) and its summary.json reads as a
    run summary (a table with ``sensors``) beside its sensors.csv."""
    import json

    folder = Path(folder)
    if not (folder / "summary.json").is_file() or not (folder / "sensors.csv").is_file():
        return False
    try:
        summary = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        return False
    if not isinstance(summary, dict) or not isinstance(summary.get("sensors"), dict):
        return False
    return folder_scenario_sha256(folder) == scenario_sha


def task_of(case, out: str | Path, sweep_source: str) -> dict:
    """What a worker needs for one case (plain data: it crosses process and host borders)."""
    return {"name": case.name, "index": case.index, "folder": str(Path(os.path.abspath(case_folder(out, case)))),
            "scenario": resolved_tree(case.scenario), "scenario_source": case.scenario.source,
            "scenario_sha256": case.scenario_sha, "params": case.params, "params_sha": case.params_sha,
            "sweep": sweep_source}


def run_case(task: dict) -> dict:
    """Run one case on a worker: simulate, write its run folder and ``case.json``, and return
    its table row built from that folder (:func:`trainbridge.sweep.table.case_row`).

    Never raises for a failing case: returns ``{"status": "failed", "error": "Type: message"}``
    (with the traceback), so one case's error does not stop the others."""
    from ..api import run
    from ..io import atomic_write_json
    from ..scenario import Scenario
    from .naming import scenario_sha256

    t0 = time.perf_counter()
    folder = Path(task["folder"])
    try:
        sc = Scenario(task["scenario"], f"{task['scenario_source']} [{task['name']}]", folder.parent)
        if scenario_sha256(sc) != task["scenario_sha256"]:   # a worker with another trainbridge version
            raise InputError(task["sweep"], task["name"], "the worker's scenario validation gives another resolved "
                             "scenario than the client's; install the same trainbridge version on every worker")
        run(sc, out_dir=folder, progress=False, **_no_case_report(run))
        atomic_write_json(folder / CASE_FILE, {"case": task["name"], "index": task["index"], "sweep": task["sweep"],
                                               "params": task["params"], "params_sha": task["params_sha"],
                                               "scenario_sha256": task["scenario_sha256"]})
        row = case_row(folder)
        return {"name": task["name"], "status": "ok", "row": row, "case_wall_s": time.perf_counter() - t0,
                "host": _host()}
    except Exception as err:   # noqa: BLE001 - reported per case, the others go on
        return {"name": task["name"], "status": "failed", "error": f"{type(err).__name__}: {err}",
                "traceback": traceback.format_exc(), "case_wall_s": time.perf_counter() - t0, "host": _host()}


def _no_case_report(run) -> dict:
    """``plots=False`` where :func:`trainbridge.run` writes a per-run report (``[output] plots``):
    a sweep's report is its envelope plots; a case's own report is one ``trainbridge run`` away."""
    import inspect

    return {"plots": False} if "plots" in inspect.signature(run).parameters else {}


def _host() -> str:
    import socket

    return f"{socket.gethostname()}:{os.getpid()}"


def _ignore_sigint() -> None:
    """Pool workers leave Ctrl-C to the sweep (which stops them): a terminal's SIGINT to the
    whole process group must not turn into case failures."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class WorkerDied(Exception):
    """The process running a case ended without an answer (killed, out of memory, crashed)."""


class LocalPool:
    """Local worker processes (:class:`concurrent.futures.ProcessPoolExecutor`, started with
    'forkserver' where available, else 'spawn'); a pool broken by a dead worker is replaced."""

    def __init__(self, workers: int | None = None):
        self.workers = int(workers or os.cpu_count() or 1)
        self._pool = None
        self.description = f"local pool of {self.workers} process(es)"

    def _new(self):
        import multiprocessing as mp

        method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        ctx = mp.get_context(method)
        if method == "forkserver":   # the server imports the engine once; each worker forks from it
            ctx.set_forkserver_preload(["trainbridge.sweep.runners", "trainbridge.api", "exudyn_models.passage2d"])
        return ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx, initializer=_ignore_sigint)

    @property
    def slots(self) -> int:
        return self.workers

    def submit(self, task):
        from concurrent.futures.process import BrokenProcessPool

        if self._pool is None:
            self._pool = self._new()
        try:
            return self._pool.submit(run_case, task)
        except BrokenProcessPool:   # a worker died; its futures report it (WorkerDied) when collected
            self._broken()
            self._pool = self._new()
            return self._pool.submit(run_case, task)

    def wait_any(self, futures, timeout):
        return wait(futures, timeout=timeout, return_when=FIRST_COMPLETED)[0]

    def result(self, fut) -> dict:
        from concurrent.futures.process import BrokenProcessPool

        try:
            return fut.result()
        except BrokenProcessPool as err:
            self._broken()
            raise WorkerDied(f"worker process died ({err})") from None

    def _broken(self):
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None

    def close(self, kill: bool = False):
        if self._pool is None:
            return
        procs = list(getattr(self._pool, "_processes", {}).values())
        self._pool.shutdown(wait=not kill, cancel_futures=True)
        if kill:
            for p in procs:
                if p.is_alive():
                    p.terminate()
            for p in procs:
                p.join(timeout=5)
        self._pool = None


class DaskPool:
    """Cases as tasks on a Dask distributed cluster (a ``Client`` given, or one connected to
    ``scheduler``, e.g. ``tcp://host:8786``).  Each worker needs trainbridge (with exudyn)
    installed and the sweep's output folder mounted at the same path."""

    def __init__(self, client=None, scheduler: str | None = None):
        from ..cluster import dask_client

        self._own = client is None
        self.client = client if client is not None else dask_client(scheduler)
        self._futures: list = []
        self.description = f"Dask cluster at {self.client.scheduler.address}"

    @property
    def slots(self) -> int:
        """Tasks kept in flight: twice the cluster's threads (the scheduler queues the rest)."""
        try:
            n = sum(self.client.nthreads().values())
        except Exception:   # noqa: BLE001
            n = 1
        return max(2, 2 * n)

    def submit(self, task):
        fut = self.client.submit(run_case, task, key=f"trainbridge-case-{task['name']}-{os.urandom(4).hex()}",
                                 pure=False, retries=0)
        self._futures = [f for f in self._futures if not f.done()] + [fut]
        return fut

    def wait_any(self, futures, timeout):
        from distributed import wait as dwait

        try:
            return dwait(list(futures), timeout=timeout, return_when="FIRST_COMPLETED").done
        except Exception:   # noqa: BLE001 - distributed's TimeoutError: nothing finished yet
            return set()

    def result(self, fut) -> dict:
        try:
            return fut.result()
        except Exception as err:   # noqa: BLE001 - KilledWorker, CancelledError, ...
            raise WorkerDied(f"{type(err).__name__}: {err}") from None

    def close(self, kill: bool = False):
        """Release the cluster; ``kill`` (an interrupted sweep): cancel the cases still queued
        or running there first (a Client passed in stays open)."""
        if kill and self._futures:
            try:
                self.client.cancel([f for f in self._futures if not f.done()])
            except Exception:   # noqa: BLE001 - a lost scheduler: nothing left to cancel
                pass
        self._futures = []
        if self._own:
            self.client.close()


@dataclass
class SweepResult:
    """What a sweep did: the table and, by case name, what ran, was skipped or failed."""

    out: Path
    table: object
    ran: list = field(default_factory=list)
    skipped: list = field(default_factory=list)
    failed: dict = field(default_factory=dict)
    #: case name -> "host:pid" of the worker that ran it (cases run now)
    hosts: dict = field(default_factory=dict)
    interrupted: bool = False
    wall_s: float = 0.0

    @property
    def table_path(self) -> Path:
        return self.out / TABLE_FILE


def _finished_row(folder: Path, scenario_sha: str):
    """The table row of a finished case folder, or None (not finished, or unreadable: then
    the case runs again)."""
    from ..errors import TrainbridgeError

    if not finished(folder, scenario_sha):
        return None
    try:
        return case_row(folder)
    except (TrainbridgeError, OSError, ValueError, KeyError):
        return None


def collect(spec, out: str | Path) -> dict:
    """Outcomes of the finished cases already in ``out`` (rows read from their folders)."""
    done = {}
    for c in spec.cases:
        row = _finished_row(case_folder(out, c), c.scenario_sha)
        if row is not None:
            done[c.name] = {"status": "ok", "row": row}
    return done


def run_sweep(sweep, out: str | Path, workers: int | None = None, client=None, scheduler: str | None = None,
              rerun: bool = False, log=None) -> SweepResult:
    """Run every unfinished case of a sweep and write its results table.

    Parameters
    ----------
    sweep : str, Path, dict or SweepSpec
        The sweep file (:func:`trainbridge.sweep.load_sweep`).
    out : str or Path
        Output folder: ``cases/<case>/`` run folders, ``results.parquet``, ``sweep.json``.
        On a cluster, a path every worker sees (a shared filesystem).
    workers : int, optional
        Local worker processes (default: the CPU count).
    client : distributed.Client, optional
        Run on this Dask cluster instead of local processes.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``) to connect to.
    rerun : bool
        Rerun finished cases too.
    log : callable, optional
        Called with one line of progress text per event (default: stderr).
    """
    from ..io import atomic_write_json
    from .spec import load_sweep

    log = log or (lambda s: print(s, file=sys.stderr, flush=True))
    t0 = time.perf_counter()
    spec = load_sweep(sweep)
    out = Path(out)
    (out / CASES_DIR).mkdir(parents=True, exist_ok=True)
    atomic_write_json(out / SWEEP_FILE, {**spec.to_dict(), "cases": [
        {"case": c.name, "index": c.index, "params": c.params, "params_sha": c.params_sha,
         "scenario_sha256": c.scenario_sha} for c in spec.cases]})
    outcomes = {} if rerun else collect(spec, out)
    result = SweepResult(out, None, skipped=[c.name for c in spec.cases if c.name in outcomes])
    todo = [c for c in spec.cases if c.name not in outcomes]
    pool = None
    if todo:
        pool = DaskPool(client, scheduler) if (client is not None or scheduler) else LocalPool(workers)
        log(f"sweep {spec.name}: {len(spec.cases)} cases, {len(result.skipped)} finished earlier, "
            f"{len(todo)} to run on {pool.description}")
    else:
        log(f"sweep {spec.name}: all {len(spec.cases)} cases finished earlier")
    try:
        if pool is not None:
            _dispatch(pool, todo, out, spec, outcomes, result, log,
                      lambda force=False: _maybe_write(spec, outcomes, out, force))
            if isinstance(pool, DaskPool):
                _check_shared(spec, out, outcomes, result, log)
    except KeyboardInterrupt:
        result.interrupted = True
        if pool is not None:
            pool.close(kill=True)
            pool = None
    finally:
        if pool is not None:
            pool.close()
        for c in todo:   # finished by a worker after the last collection (an interrupted sweep)
            row = None if c.name in outcomes else _finished_row(case_folder(out, c), c.scenario_sha)
            if row is not None:
                outcomes[c.name] = {"status": "ok", "row": row}
        result.table = build_table(spec, outcomes)
        write_table(result.table, out / TABLE_FILE)
        result.wall_s = time.perf_counter() - t0
    return result


def _check_shared(spec, out, outcomes, result, log, wait_s: float = 5.0) -> None:
    """Cases a cluster worker reported done whose run folder this machine does not see (the
    output folder is not on a filesystem shared at the same path): failed, with the reason.
    Checked once the cases are done, then again after ``wait_s`` (network filesystems may show
    new files late)."""
    def missing():
        return [c for c in spec.cases if outcomes.get(c.name, {}).get("status") == "ok" and c.name in result.ran
                and not (case_folder(out, c) / CASE_FILE).is_file()]

    lost = missing()
    if lost:
        time.sleep(wait_s)
        lost = missing()
    for c in lost:
        err = (f"NotShared: the worker {result.hosts.get(c.name, '?')} wrote the run folder {case_folder(out, c)} "
               "on its own filesystem; this machine does not see it. --out must be a folder that every worker "
               "and this machine see at the same path (docs/sweep.md)")
        outcomes[c.name] = {"status": "failed", "error": err}
        result.ran.remove(c.name)
        result.failed[c.name] = err
        log(f"  {c.name}: FAILED: {err}")


_last_write = [0.0]


def _maybe_write(spec, outcomes, out, force=False):
    now = time.monotonic()
    if force or now - _last_write[0] >= TABLE_EVERY_S:
        write_table(build_table(spec, outcomes), out / TABLE_FILE)
        _last_write[0] = now


def _dispatch(pool, todo, out, spec, outcomes, result, log, write):
    """Keep ``pool.slots`` cases in flight until every case has an outcome."""
    queue = [task_of(c, out, spec.source) for c in todo]
    queue.reverse()   # pop() from the end: cases start in sweep order
    deaths: dict = {}
    inflight: dict = {}
    n_total, n_done = len(todo), 0
    while queue or inflight:
        while queue and len(inflight) < pool.slots:
            task = queue.pop()
            inflight[pool.submit(task)] = task
        done = pool.wait_any(set(inflight), timeout=1.0)
        for fut in done:
            task = inflight.pop(fut)
            try:
                o = pool.result(fut)
            except WorkerDied as err:
                deaths[task["name"]] = deaths.get(task["name"], 0) + 1
                if deaths[task["name"]] < MAX_WORKER_DEATHS:
                    log(f"  {task['name']}: {err}; running it again")
                    queue.append(task)
                    continue
                o = {"name": task["name"], "status": "failed",
                     "error": f"WorkerDied: {err} ({deaths[task['name']]} times)"}
            n_done += 1
            outcomes[task["name"]] = o
            if o.get("host"):
                result.hosts[task["name"]] = o["host"]
            if o["status"] == "ok":
                result.ran.append(task["name"])
                log(f"  [{n_done}/{n_total}] {task['name']}: ok ({o.get('case_wall_s', 0):.2f} s)")
            else:
                result.failed[task["name"]] = o["error"]
                log(f"  [{n_done}/{n_total}] {task['name']}: FAILED: {o['error']}")
        if done:
            write()
    write(True)


__all__ = ["run_sweep", "run_case", "finished", "case_folder", "collect", "LocalPool", "DaskPool", "SweepResult",
           "TABLE_FILE", "CASES_DIR", "SWEEP_FILE"]

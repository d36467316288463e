"""The diagnosis pipeline: align → locate → shortlist → calibrate → select → report.

Selection criterion
-------------------
Residuals of one passage are strongly autocorrelated, so raw sample counts overstate the
evidence.  Each comparison uses the effective sample size n_eff = Σ_channels n/τ_int of the
residual of the simpler model (τ_int: integrated autocorrelation time, Geyer's initial
positive sequence) in a Gaussian BIC:

    BIC = n_eff · ln(RSS / n) + k · ln(n_eff)

and an effect is accepted when ΔBIC > 10 ("very strong" evidence, Kass & Raftery 1995) *and*
it removes at least half of the misfit above the noise floor (RSS − RSS_noise,
:data:`MIN_NAMED_SHARE`), so that model-form error alone (which every calibrated effect can
nibble at) does not pass as physics, *and* its share is consistent across sensor types and
windows (:func:`groups_consistent`),
*and* the misfit it removes is at least half the noise's own RSS (:data:`MIN_NOISE_SHARE`), so
that when the alignment has left little above the noise a 30 % nibble of it does not pass.
A damping or added-mass hypothesis must also remove ≥ 30 % of the excess misfit of the free
vibration after the train has left (the bridge alone): a change of bridge damping or mass that
only helps while the train is on the span is vehicle interaction (docs/diagnosis.md, signature table).
"none" is the baseline; a second effect is added greedily on top of the first and accepted
by the same tests against the one-effect model (the candidates: the best by ΔBIC and those
whose own change matches the first's remainder, :func:`second_candidates`).  When nothing is
accepted alone but the best effect fails only the consistency across groups, it is tried with
a second effect, and the pair is named only if it passes every test against the nominal.
When nothing is accepted while the misfit above the noise is large (:data:`UNEXPLAINED_MIN_EXCESS`), the answer is "unexplained":
model-form error not in the vocabulary, located in the atlas (:func:`explanation`).

References
----------
Schwarz G. (1978) Estimating the dimension of a model, Ann. Statist. 6(2):461-464.
Kass R.E. & Raftery A.E. (1995) Bayes factors, J. Am. Stat. Assoc. 90(430):773-795.
Sokal A. (1997), Geyer C.J. (1992): see :func:`~trainbridge.diagnosis.signals.integrated_autocorrelation_time`.
"""
from __future__ import annotations

import logging
import multiprocessing as mp
import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

import numpy as np

from ..cluster import dask_client
from ..errors import InputError
from ..log import Progress, demoted, drain, duration_text, event, forward_to, pump
from ..scenario import Scenario, load_scenario
from ..train import build_train
from .align import QUIET_APPROACH, align_with_drift
from .atlas import make_bands, residual_atlas, significant, windows
from .calibrate import Fitted, Problem, calibrate, refine, simulation_budget
from .candidates import Context, applicable, library, location_m
from .model import SimSettings, predict, prepare_fit_data
from .recording import read_recording
from .signals import comb_contrast, effective_sample_size

DELTA_BIC = 10.0
MIN_EXCESS_CUT = 0.30
#: least misfit an accepted effect must remove, as a fraction of the noise's own share of the
#: misfit (RSS_noise): an effect that explains less than half of what the noise holds cannot be
#: told from fitting noise and model-form error once the alignment has removed the rest (a
#: 0.06 mm "irregularity" removed 0.15 of it in a planar-car control; the weakest real effect
#: of the generated cases, the wheel flat, removes 1.6) [-]
MIN_NOISE_SHARE = 0.5
#: least share of the misfit above the noise (RSS − RSS_noise) an effect must remove to be
#: named, the second effect of what the first left (docs/diagnosis.md, "Honesty"): true effects
#: of the generated cases removed 0.94-0.99 of it, alternative explanations of the same case
#: 0.24-0.85, spurious additions 0.00-0.16 [-]
MIN_NAMED_SHARE = 0.5
#: an effect's signature is consistent when every group (sensor type × window,
#: :func:`signature_groups`) that holds at least :data:`SIGNATURE_GROUP_MIN_EXCESS` of the
#: misfit above the noise sees at least :data:`SIGNATURE_GROUP_MIN_RATIO` times the effect's
#: overall share removed: true effects of the generated cases reached 0.77-1.0 in their
#: weakest group, alternatives 0.41-0.61 and spurious ones negative [-]
SIGNATURE_GROUP_MIN_EXCESS = 0.15
SIGNATURE_GROUP_MIN_RATIO = 0.5
#: the misfit above the noise is "large" — nothing named means model-form error not in the
#: vocabulary, not "the nominal model stands" — when it is at least this many times the
#: noise's own RSS (NRMSE ≥ √5 ≈ 2.2 × the noise's): the generated moving-force control left
#: 0.19 compared on 0-30 Hz and 2.36 on 0-8 Hz (the noise shrinks with the band, the truth's
#: finer model form does not), the planar control about 0.6; physics outside the vocabulary
#: left 2487, the sprung-mass control 9.6, the cases of issue 16 15-112 [-]
UNEXPLAINED_MIN_EXCESS = 4.0
#: least comb contrast (:func:`~trainbridge.diagnosis.signals.comb_contrast`) of the aligned
#: nominal's residual in the accelerations on the span at the wheel-revolution frequency
#: v/(2πR) for the wheel-flat candidate to be tried: generated cases gave 2.54-4.09 with a
#: 1 mm flat (4 cases) and 0.41-1.22 without one (16 cases); the old comb ratio of the
#: recording (gate 0.03) read 0.001-0.29 without a flat and 0.037-0.050 with one, and fired on
#: three cases without (docs/diagnosis.md, "Honesty") [-]
FLAT_COMB_MIN = 1.8
#: fewest harmonics k·v/(2πR) in the compared band for the comb to be tested at all [-]
FLAT_COMB_MIN_HARMONICS = 2

log = logging.getLogger("trainbridge.diagnosis")


def _calib_task(args, index=None):
    """One calibration task (problem, fixed terms, candidate or "refine", budget); a worker
    process tells the parent's progress that it starts task ``index`` (:func:`trainbridge.log.event`)."""
    p, fixed, cand, max_sims = args
    if index is not None:
        event("start", index)
    if cand == "refine":
        return refine(p, fixed, max_sims)
    return calibrate(p, fixed, cand, max_sims)


class _Calibrations:
    """The calibration tasks of one :func:`_run_all` on the stage's :class:`Progress`: their
    budgets (:func:`~trainbridge.diagnosis.calibrate.simulation_budget`) are added to its
    total, each task's unused budget taken off when it ends, and the detail names the
    candidates being calibrated ("2/7 done, now damping, added_mass")."""

    def __init__(self, progress: Progress, tasks):
        self.progress = progress
        self.keys = [t[2].key if t[2] != "refine" else "refine " + "+".join(c.key for c, _ in t[1] if c.kind != "speed")
                     for t in tasks]
        self.budgets = [simulation_budget(t[2], t[3]) for t in tasks]
        self.running: dict[int, str] = {}
        self.n_done = 0
        progress.add_total(sum(self.budgets))

    def start(self, i: int) -> None:
        self.running[i] = self.keys[i]
        self._show()

    def end(self, i: int, fitted: Fitted) -> None:
        self.running.pop(i, None)
        self.n_done += 1
        self.progress.add_total(fitted.n_sims - self.budgets[i])
        log.debug("calibrated %s: %d simulations, %.1f s, rss %.4g", self.keys[i], fitted.n_sims, fitted.wall_s,
                  fitted.evaluation.rss)
        self._show()

    def _show(self) -> None:
        head = f"{self.n_done}/{len(self.keys)} done" if len(self.keys) > 1 else ""
        now = ", ".join(self.running.values())
        self.progress.set_detail(", now ".join(x for x in (head, now) if x))


def _run_all(tasks, workers, progress: Progress | None = None, client=None):
    """Fitted results of the calibration tasks (:func:`_calib_task`), in ``workers`` spawned
    processes when more than one, or as tasks on the Dask cluster of ``client``
    (``distributed.Client``); each task (and, in local processes, each simulation) reported on
    ``progress``."""
    progress = progress or Progress(enabled=False)
    track = _Calibrations(progress, tasks)
    if client is not None and len(tasks) > 1:
        return _run_dask(tasks, client, track)
    if workers <= 1 or len(tasks) <= 1:
        out = []
        for i, t in enumerate(tasks):
            track.start(i)
            out.append(_calib_task(t))
            track.end(i, out[-1])
        return out
    ctx = mp.get_context("spawn")
    q = ctx.Queue() if progress.enabled else None
    pool = dict(initializer=forward_to, initargs=(q,)) if q is not None else {}
    try:
        return _run_pool(tasks, workers, progress, track, ctx, q, pool)
    except BrokenProcessPool as err:
        raise RuntimeError(
            "a calibration worker process died before it could report (BrokenProcessPool). Workers are spawned: each "
            "re-imports the script that called diagnose(), so a script must call it under "
            "`if __name__ == \"__main__\":`; otherwise the worker was killed (out of memory?). workers=1 runs the "
            "calibrations in this process and shows the error itself") from err


def _run_dask(tasks, client, track):
    """The Dask part of :func:`_run_all`: one task per calibration on the cluster; a task that
    fails or whose worker dies raises one error naming the candidate."""
    import os

    from distributed import as_completed

    futures = [client.submit(_calib_task, t, key=f"trainbridge-calibrate-{track.keys[i].replace(' ', '_')}-{os.urandom(4).hex()}",
                             pure=False, retries=0) for i, t in enumerate(tasks)]
    index = {f.key: i for i, f in enumerate(futures)}
    for i in range(len(tasks)):
        track.start(i)
    out: list = [None] * len(tasks)
    try:
        for f in as_completed(futures):
            i = index[f.key]
            try:
                out[i] = f.result()
            except Exception as err:   # noqa: BLE001 - KilledWorker, a remote exception, a lost scheduler
                raise RuntimeError(f"the calibration of {track.keys[i]} failed on the Dask cluster at "
                                   f"{client.scheduler.address}: {type(err).__name__}: {err}") from err
            track.end(i, out[i])
    finally:
        client.cancel([f for f in futures if not f.done()])
    return out


def _run_pool(tasks, workers, progress, track, ctx, q, pool):
    """The process-pool part of :func:`_run_all`."""
    with ProcessPoolExecutor(max_workers=min(workers, len(tasks)), mp_context=ctx, **pool) as ex:
        futures = [ex.submit(_calib_task, t, i) for i, t in enumerate(tasks)]
        if q is not None:
            index = {f: i for i, f in enumerate(futures)}

            def done(f):
                if f.exception() is None:
                    track.end(index[f], f.result())

            pump(q, futures, progress, on_event=lambda _kind, i: track.start(i), on_done=done)
        out = [f.result() for f in futures]
    if q is not None:   # what the workers sent after their result (their queues are flushed at exit)
        drain(q, progress)
    return out


def bic(rss: float, n: int, n_eff: float, k: int) -> float:
    """Gaussian BIC with an effective sample size (module docstring) [-]."""
    return float(n_eff * np.log(max(rss, 1e-300) / n) + k * np.log(n_eff))


#: least relative change of the first frequency, recording against model, that shortlists the
#: stiffness family (and added mass) whatever the noise: the truth's finer mesh and modes in the
#: generated cases move f1 by well under 1 % [-]
F1_CHANGE_FLOOR = 0.01
#: the f1 change must also exceed this many standard deviations of the estimate under the
#: recording's noise (:func:`identify_f1`, parametric bootstrap) [-]
F1_CHANGE_SIGMAS = 3.0
#: an f1 estimate whose noise std exceeds this fraction of f1 is not used [-]
F1_MAX_SIGMA_REL = 0.03
#: shortest free vibration fitted by the damped-mode least squares, in periods of the model's f1 [-]
F1_MIN_FREE_PERIODS = 0.75
F1_BOOTSTRAP = 8


def identify_f1(fit, yo: np.ndarray, m_base: np.ndarray, noise_std: np.ndarray, frequencies_hz, t_on: float,
                t_off: float, zeta_model: float, seed: int = 0) -> dict:
    """First bridge frequency of the recording against the model's, all channels together
    (each divided by its noise std, so that every channel counts by its signal-to-noise ratio).

    From the free vibration after the last axle has left, if it lasts at least
    :data:`F1_MIN_FREE_PERIODS` periods of the model's f1: the modes below the cut-off fitted
    to all channels by least squares (:func:`~trainbridge.diagnosis.signals.free_decay_frequency`,
    good down to about a period).  Otherwise, or if that estimate is too uncertain: the
    forced response from the first axle's arrival on, as the ratio of the recording's pooled
    spectrum to the model's — the same train drives both, so the ratio is that of the
    bridge's frequency response functions near f1
    (:func:`~trainbridge.diagnosis.signals.frf_ratio_frequency`).  The free-decay fit is also
    applied to the model on the same window, and the change f_rec/f_model − 1 taken, so that
    the estimator's own bias on a short window cancels.

    Its uncertainty is a parametric bootstrap: the estimator on the model plus
    :data:`F1_BOOTSTRAP` draws of white noise of the channels' noise std, low-passed as the
    recording (Efron B. & Tibshirani R.J. (1993) An Introduction to the Bootstrap, Chapman &
    Hall, §6.5).  The stiffness family is shortlisted when |change| exceeds
    ``f1_change_gate`` = max(:data:`F1_CHANGE_FLOOR`, :data:`F1_CHANGE_SIGMAS` · σ_rel).

    Returns features: ``f1_recording_hz``, ``f1_model_free_hz`` (the model by the same
    estimator), ``f1_change``, ``f1_method`` ("free_vibration_fit", "forced_response_frf"
    or None), ``f1_sigma_rel``, ``f1_change_gate``, ``f1_window_s`` and ``f1_note``.
    """
    from .signals import free_decay_frequency, frf_ratio_frequency, lowpass

    f1 = float(frequencies_hz[0])
    sig = np.maximum(noise_std, 1e-300)[:, None]
    rec, mod = yo / sig, m_base / sig
    rng = np.random.default_rng(seed)

    def noise_draw():
        e = lowpass(rng.standard_normal(yo.shape), fit.fs_hz, fit.f_cut_hz)
        return e / np.std(e, axis=1, keepdims=True)

    draws = [noise_draw() for _ in range(F1_BOOTSTRAP)]
    out = {"f1_recording_hz": None, "f1_model_free_hz": None, "f1_change": None, "f1_method": None, "f1_sigma_rel": None,
           "f1_change_gate": None, "f1_window_s": None, "f1_note": ""}
    notes = []
    free = fit.t >= t_off + 0.05
    methods = []
    if free.sum() / fit.fs_hz >= F1_MIN_FREE_PERIODS / f1:
        def est_free(x, _ref):
            return free_decay_frequency(x, fit.fs_hz, frequencies_hz)
        methods.append(("free_vibration_fit", free, est_free))
    else:
        notes.append(f"free vibration {free.sum() / fit.fs_hz:.2f} s, under {F1_MIN_FREE_PERIODS} period of f1")

    def est_forced(x, ref):
        return f1 if x is ref else frf_ratio_frequency(x, ref, fit.fs_hz, f1, zeta_model)
    methods.append(("forced_response_frf", fit.t >= t_on, est_forced))
    for name, mask, est in methods:
        mm = mod[:, mask]
        fr, fm = est(rec[:, mask], mm), est(mm, mm)
        boot = np.array([est(mm + d[:, mask], mm) for d in draws])
        if not (np.isfinite(fr) and np.isfinite(fm)) or not np.all(np.isfinite(boot)):
            notes.append(f"{name}: no estimate")
            continue
        s_rel = float(np.std(boot, ddof=1) / fm)
        if s_rel > F1_MAX_SIGMA_REL:
            notes.append(f"{name}: noise std {100 * s_rel:.1f} % of f1, too uncertain")
            continue
        out.update(f1_recording_hz=float(fr), f1_model_free_hz=float(fm), f1_change=float(fr / fm - 1), f1_method=name,
                   f1_sigma_rel=s_rel, f1_change_gate=float(max(F1_CHANGE_FLOOR, F1_CHANGE_SIGMAS * s_rel)),
                   f1_window_s=float(mask.sum() / fit.fs_hz))
        break
    out["f1_note"] = "; ".join(notes)
    return out


def _features(fit, al, m_base, pred, t_on, t_off, zeta_model):
    """Signature features: the first frequency of recording and model (:func:`identify_f1`),
    the static gains and how the noise was estimated."""
    f1 = pred.frequencies_hz[0]
    feats = {"f1_model_hz": float(f1), "static_gain_median": None, "noise_estimated_from": al.quiet_source,
             "noise_estimated": bool(al.noise_estimated)}
    static = [k for k, q in enumerate(fit.quantities) if q in ("displacement", "strain", "stress")]
    if static:
        feats["static_gain_median"] = float(np.median(al.gains[static]))
    feats.update(identify_f1(fit, fit.y - al.offsets[:, None], m_base, al.noise_std, pred.frequencies_hz, t_on, t_off,
                             zeta_model))
    return feats


#: lower edge of the band in which the wheel-flat comb is looked for [Hz]
FLAT_COMB_F_LO_HZ = 3.0


def _flat_comb(fit, x, t_on, t_off, v, radius_m):
    """Comb contrast of ``x`` (the aligned nominal's residual) in the accelerations (all
    channels without accelerometers) on the span at the wheel-revolution frequency v/(2πR):
    the model's own modes and axle lines are out of the residual (the wheel-flat signature,
    docs/diagnosis.md); None when fewer than :data:`FLAT_COMB_MIN_HARMONICS` of its
    harmonics lie in the compared band (a single line cannot be told from a mode)."""
    on = (fit.t >= t_on) & (fit.t <= t_off)
    rows = [k for k, q in enumerate(fit.quantities) if q == "acceleration"] or list(range(fit.n_channels))
    f0 = v / (2 * np.pi * radius_m)
    n_harm = int(fit.f_cut_hz // f0) - int(np.ceil(FLAT_COMB_F_LO_HZ / f0)) + 1
    if on.sum() < 32 or n_harm < FLAT_COMB_MIN_HARMONICS:
        return None
    return comb_contrast(x[rows][:, on], fit.fs_hz, f0, FLAT_COMB_F_LO_HZ, fit.f_cut_hz)


def shortlist(cells, feats, lib, ctx, al, fit, max_physics: int = 6) -> list[tuple[str, str]]:
    """Candidates whose signature (docs/diagnosis.md, signature table) shows in the atlas, strongest first.

    Returns (key, reason) pairs.  Nothing significant outside the approach → empty."""
    out = []

    def z(cs):
        return float(sum(min(c["z"], 1e4) for c in cs))

    qs = [c for c in significant(cells, "on_span", "quasi_static")]
    qs_static = [c for c in qs if fit.quantities[fit.names.index(c["sensor"])] in ("displacement", "strain", "stress")]
    modal_on = significant(cells, "on_span", "mode")
    modal_free = significant(cells, "free_vibration", "mode")
    high_on = significant(cells, "on_span", "high") + significant(cells, "on_span", "axle_harmonics")
    df = feats.get("f1_change")
    dfs = abs(df) > feats.get("f1_change_gate", F1_CHANGE_FLOOR) if df is not None else False
    gmed = feats.get("static_gain_median") or 1.0
    scores = {}
    if qs_static or dfs:
        why = []
        if qs_static:
            why.append(f"quasi-static misfit on {len({c['sensor'] for c in qs_static})} static channel(s) (static gain {gmed:.3f})")
        if dfs:
            why.append(f"free-vibration frequency {100 * df:+.1f} %")
        base = z(qs_static) + (50.0 * abs(df) * 100 if dfs else 0.0)
        for key in ("stiffness_loss", "elastic_bearings", "rotational_restraint"):
            bonus = 1.0
            if key == "rotational_restraint" and gmed < 1:
                bonus = 2.0
            if key in ("stiffness_loss", "elastic_bearings") and gmed > 1:
                bonus = 2.0
            scores[key] = (base * bonus, "; ".join(why))
    if dfs or modal_on or modal_free:
        scores["added_mass"] = (z(modal_on + modal_free) + (100.0 * abs(df) * 100 if dfs else 0.0),
                                "modal-band misfit" + (f", f1 {100 * df:+.1f} % with statics {'unchanged' if abs(gmed - 1) < 0.03 else 'changed'}" if dfs else ""))
    if modal_free or modal_on:
        scores["damping"] = (z(modal_free) * 2 + z(modal_on), "modal-band misfit in free vibration / build-up")
    on_any = significant(cells, "on_span")
    if on_any:  # a confounder to check first (docs/diagnosis.md, signature table): always tried when the passage misfits
        scores["speed_change"] = (max(0.5 * z(qs), 1e-3), "misfit while the train is on the span (timing)")
    if modal_on and "vehicle_bridge_interaction" in lib:
        scores["vehicle_bridge_interaction"] = (z(modal_on), "modal-band misfit only while the train is on the span")
    qs_strain = [c for c in qs_static if fit.quantities[fit.names.index(c["sensor"])] in ("strain", "stress")]
    if qs_strain and not high_on:  # smoothed axle peaks in the strain influence lines
        scores["ballast_load_spreading"] = (0.3 * z(qs_strain), "quasi-static strain misfit while the train is on the span")
    if high_on:
        for key in ("ballast_load_spreading", "track_irregularity", "track_profile", "wheel_flat", "wheel_impact"):
            if key in ("wheel_flat", "wheel_impact") and (feats.get("flat_comb_contrast") or 0.0) < FLAT_COMB_MIN:
                continue  # no comb at the wheel-revolution frequency: no flat, no impact
            if key in lib:
                scores[key] = (z(high_on), "misfit in the high / axle-passing bands while the train is on the span")
    if high_on or modal_on:  # how the rail joins the bridge: the axles' entry and exit excite the modes and above
        scores["track_transition"] = (z(high_on) + z(modal_on), "misfit in the modal / high bands while the train is on "
                                      "the span (axles entering and leaving)")
    # the high-band excitations (irregularity, wheel flat, load spreading, the rail over the
    # joints) score alike and below the global quasi-static misfit that any model-form error
    # leaves: like speed_change they are tried whenever their own signature shows, beyond the cap
    beyond_cap = {"speed_change"} | ({"ballast_load_spreading", "track_irregularity", "track_profile", "wheel_flat", "wheel_impact"}
                                     if high_on else set()) | ({"track_transition"} if high_on or modal_on else set())
    for key, (s, why) in sorted(scores.items(), key=lambda kv: -kv[1][0]):
        if key in lib and applicable(lib[key], ctx) and (len(out) < max_physics or key in beyond_cap):
            out.append((key, why))
    n_acc = sum(q == "acceleration" for q in fit.quantities)
    for k, name in enumerate(fit.names):
        if fit.quantities[k] == "acceleration" and n_acc < 3:
            continue  # an acceleration amplitude depends on all the dynamics: no reference to compare its gain with
        if al.gain_outlier[k] and significant(cells, "on_span", "quasi_static", name):
            out.append((f"sensor_gain:{name}", f"{name} alone scales by {al.gains[k]:.3f} against the others' median"))
    return out


#: default bound of the train load factor profiled in the alignment: axle loads of a passage
#: are seldom known to better than ± 10 % (payload, passengers, water and fuel) [-]
LOAD_TOLERANCE = 0.10


def diagnose(scenario, recording, out_dir=None, *, workers: int = 2, max_sims: int = 40, f_cut_hz: float | None = None,
             max_physics: int = 7, second_effect: bool = True, recording_name: str | None = None, plots: bool = True,
             load_tolerance: float = LOAD_TOLERANCE, progress: bool | str = False, exclude: tuple = (),
             client=None, scheduler: str | None = None) -> dict:
    """Diagnose ``recording`` against the nominal ``scenario``.

    Parameters
    ----------
    scenario : path, dict or Scenario  Nominal model; its sensors name the recording's columns.
    recording : path or DataFrame  ``time_s`` [s] + one column per sensor (SI units).
    out_dir : path, optional  Where diagnosis.json, calibrated.toml and report.html go.
    workers : int  Processes calibrating candidates in parallel [-].
    max_sims : int  Simulation budget per candidate calibration [-].
    f_cut_hz : float, optional  Upper edge of the compared band [Hz].
    max_physics : int  Most physics candidates calibrated [-].
    second_effect : bool  Try a second effect on top of the first.
    load_tolerance : float  The train load factor (``train.load_factor``) is fitted within
        1 ± this, as a confounder of the passage; 0 keeps the scenario's loads (a weighed
        train) [-].
    exclude : tuple of str  Candidate keys left out of the library (e.g. ``("rotational_restraint",)``):
        what a diagnosis says of physics outside its vocabulary (tests/diagnosis).
    client : distributed.Client, optional  Calibrate the candidates as tasks on this Dask
        cluster instead of ``workers`` local processes (each worker needs trainbridge with
        exudyn; a calibration sends its problem and returns its fit, no files are shared).
    scheduler : str, optional  Address of a Dask scheduler (``tcp://host:8786``) to connect
        to for the same (closed again at the end).
    progress : bool or "auto" | "on" | "off"  Report the stages (:data:`STAGES`), the
        candidates being calibrated, the simulations done out of each stage's budget and the
        time left (:class:`trainbridge.log.Progress`: one line redrawn on a terminal, INFO log
        lines every 10 s otherwise); "auto" is "on" (a diagnosis takes minutes).

    Returns
    -------
    dict  The content of diagnosis.json (plus private arrays under ``"_arrays"``).

    The warnings of the calibration runs (coarse steps on purpose) are logged at DEBUG, not
    WARNING.
    """
    t_wall = time.perf_counter()
    if not 0.0 <= load_tolerance < 0.5:   # before any work
        raise InputError("diagnose", "load_tolerance (--load-tolerance)", f"got {load_tolerance:g}; allowed: >= 0 and < 0.5")
    sc = load_scenario(scenario)
    names = [s["name"] for s in sc["sensors"]]
    rec = read_recording(recording, names, recording_name)
    fit = prepare_fit_data(rec, sc, f_cut_hz)
    settings = SimSettings.for_fit(sc, fit)
    show = progress not in (False, None, "off")
    stages = STAGES if out_dir is not None else STAGES[:-1]
    own = client is None and scheduler is not None
    if own:
        client = dask_client(scheduler)
    try:
        with Progress(len(stages), enabled=show) as prog, demoted("trainbridge.run"):
            result = _pipeline(sc, fit, settings, prog, recording=recording, out_dir=out_dir, workers=workers,
                               max_sims=max_sims, max_physics=max_physics, second_effect=second_effect,
                               recording_name=recording_name, plots=plots, load_tolerance=load_tolerance, t_wall=t_wall,
                               exclude=tuple(exclude), client=client)
            prog.close(f"diagnosis done: {prog.done_all} simulations in {duration_text(time.perf_counter() - t_wall)}")
    finally:
        if own:
            client.close()
    return result


#: the stages of a diagnosis as its progress names them (the last only with an output folder)
STAGES = ("aligning clock, speed and offsets", "baseline: refitting the speed",
          "locating the misfit, shortlisting candidates", "calibrating candidates",
          "confirming: refining the chosen effect, trying a second", "writing diagnosis.json and report.html")


def _pipeline(sc, fit, settings, prog: Progress, *, recording, out_dir, workers, max_sims, max_physics, second_effect,
              recording_name, plots, load_tolerance, t_wall, exclude=(), client=None) -> dict:
    """:func:`diagnose` after its inputs are read: align → locate → shortlist → calibrate →
    select → report, each stage announced on ``prog``."""
    prog.stage(STAGES[0])
    fit_rec = fit   # as recorded; ``fit`` goes on without the sensors' drifts
    al, pred_al, fit = align_with_drift(sc, fit, settings)
    log.debug("aligned: %d simulations, clock offset %+.3f s, speed %.3f m/s", al.n_runs, al.time_offset_s,
              al.speed_m_per_s)
    prog.stage(STAGES[1])   # its total: the speed refit's budget (_run_all) and the unaligned nominal run
    base = sc.with_value("train.speed_m_per_s", al.speed_m_per_s)
    ctx = Context.of(base)
    lib = library(ctx)
    prob = Problem(base, fit, settings, al.time_offset_s, al.offsets, ctx, load_tolerance)
    # the baseline: nominal with the speed refitted at unit gains (the alignment profiled them)
    none = _run_all([(prob, [], lib["speed"], max_sims)], 1, prog)[0]
    v_none = none.terms[0][1]["speed_m_per_s"]
    base = sc.with_value("train.speed_m_per_s", v_none)
    ctx = Context.of(base)
    lib = {k: c for k, c in library(ctx).items() if k not in exclude}
    prob = Problem(base, fit, settings, none.evaluation.tau_s, al.offsets, ctx, load_tolerance)
    none = Fitted([], none.evaluation, none.n_sims, none.wall_s)
    prog.add_total(1)
    raw = predict(sc, fit, settings, 0.0).on_grid(fit.t, 0.0)

    n = fit.y.size
    noise_nrmse = al.noise_std / fit.scale
    rss_noise = float(fit.y.shape[1] * np.sum(noise_nrmse**2))

    # locate
    prog.stage(STAGES[2])
    t_on, t_off = al.t_arrival_s, al.t_all_off_s
    train = build_train(base)
    lengths = [c.length_m for c in train.cars]
    bands = make_bands(pred_al.frequencies_hz, fit.f_cut_hz, al.speed_m_per_s, float(np.median(lengths)))
    wins = windows(fit, t_on, t_off)
    yo = fit.y - al.offsets[:, None]
    quiet = fit.t <= t_on - 0.1
    white = None
    if al.quiet_source != QUIET_APPROACH:   # no quiet approach: each band's noise from the white-noise level
        quiet = fit.t >= fit.t[-1] - 1.0
        white = al.noise_std if al.noise_estimated else None
    resid = none.evaluation.r * fit.scale[:, None]
    cells = residual_atlas(fit, resid, yo, quiet, bands, wins, white_noise_std=white)
    feats = _features(fit, al, none.evaluation.m * none.evaluation.gains[:, None], pred_al, t_on, t_off,
                      ctx.nominal_damping or 0.02)
    feats["flat_comb_contrast"] = _flat_comb(fit, resid, t_on, t_off, v_none, ctx.wheel_radius_m)

    # explain
    short = shortlist(cells, feats, lib, ctx, al, fit, max_physics)
    log.info("shortlist: %s", ", ".join(k for k, _ in short) or "nothing misfits above the noise")
    n_workers = min(workers, len(short)) if len(short) > 1 else 1
    where = f"the Dask cluster at {client.scheduler.address}" if client is not None and len(short) > 1 else \
        f"{n_workers} worker{'s' if n_workers > 1 else ''}"
    prog.stage(f"{STAGES[3]}, {len(short)} on {where}", total=0)
    fitted = _run_all([(prob, [], lib[k], max_sims) for k, _ in short], workers, prog, client)
    n_eff0 = effective_sample_size(none.evaluation.r)
    # free vibration after the train has left: the bridge alone (for the damping check)
    free_mask = fit.t >= t_off + 0.2
    if free_mask.sum() / fit.fs_hz < 3.0 / pred_al.frequencies_hz[0]:
        free_mask = None
    groups = signature_groups(fit, t_on, t_off)
    rows = []
    for (key, why), f in zip(short, fitted):
        rows.append(_row(f, none, n, n_eff0, rss_noise, fit, al, why, free_mask, groups))
    rows.sort(key=lambda r: -r["score"])
    chosen_fit = None
    accepted = [r for r in rows if r["_accept"]]
    if accepted:
        chosen_fit = accepted[0]["_fit"]
    steps = []
    polish_sims = 0   # simulations of the refine run (counted whether or not it improved)
    prog.stage(STAGES[4], total=0)
    log.info("accepted: %s", ", ".join(r["key"] for r in accepted) or "none")
    if chosen_fit is not None:
        # polish the chosen hypothesis before anything is added to it, so that a second
        # effect is not credited with what more iterations of the first would have found
        pol = _run_all([(prob, chosen_fit.terms, "refine", max_sims)], 1, prog)[0]
        polish_sims = pol.n_sims
        if pol.evaluation.rss < chosen_fit.evaluation.rss:
            for r in rows:
                if r["_fit"] is chosen_fit:
                    r["_fit"] = pol
            pol.n_sims += chosen_fit.n_sims
            chosen_fit = pol
    # nothing accepted alone, but an effect that passes every gate except the consistency across
    # sensor types and windows may be one of two (the other explaining the group it leaves):
    # the pair is tried and named only if it is consistent as a whole (docs/diagnosis.md)
    near = None if chosen_fit is not None else next((r for r in rows if r["_near_miss"]), None)
    first = chosen_fit if chosen_fit is not None else (near["_fit"] if near is not None else None)
    if first is not None and second_effect:
        first_keys = {c.key for c, _ in first.terms if c.kind != "speed"}
        kinds1 = {c.kind for c, _ in first.terms}
        free = [r for r in rows if r["_fit"] is not first and not (set(r["_keys"]) & first_keys) and r["effect"] not in kinds1]
        # the three best physics candidates, the two whose own change best matches what the first
        # left (second_candidates), and every shortlisted sensor gain (closed form, one run each):
        # a gain error hides behind a large first effect and shows only once it is fitted
        physics = [r for r in free if r["score"] > 0 and r["effect"] != "sensor_gain"]
        others = physics[:3] + second_candidates(first, none, physics[3:], 2) + \
            [r for r in free if r["effect"] == "sensor_gain"]
        if others:
            fit2 = _run_all([(prob, first.terms, lib[r["key"]], max_sims) for r in others], workers, prog, client)
            n_eff1 = effective_sample_size(first.evaluation.r)
            rows2 = [_row(f, first, n, n_eff1, rss_noise, fit, al, "second effect on top of " + first.key, free_mask, groups)
                     for f in fit2]
            rows2.sort(key=lambda r: -r["score"])
            steps = rows2
            if rows2 and rows2[0]["_accept"]:
                if near is None:
                    chosen_fit = rows2[0]["_fit"]
                else:   # the pair against the nominal: every gate, consistency included
                    pair = _row(rows2[0]["_fit"], none, n, n_eff0, rss_noise, fit, al, "pair", free_mask, groups)
                    rows2[0]["pair_against_nominal"] = {k: pair[k] for k in ("excess_misfit_removed", "share_by_group",
                                                                             "signature_groups_consistent", "rejected_because")}
                    if pair["_accept"]:
                        chosen_fit = rows2[0]["_fit"]
                    else:
                        rows2[0]["_accept"] = False
                        rows2[0]["rejected_because"] = rows2[0]["rejected_because"] + \
                            ["the pair fails against the nominal: " + "; ".join(pair["rejected_because"])]
    chosen = [c.kind for c, _ in chosen_fit.terms if c.kind != "speed"] if chosen_fit else []
    offset_rows = []
    for k, nm in enumerate(fit.names):
        if al.offset_significant[k]:
            offset_rows.append(_offset_row(k, nm, fit, al, none))
            if "sensor_offset" not in chosen:
                chosen.append("sensor_offset")
    drift_rows = [_drift_row(k, nm, fit_rec, al, none) for k, nm in enumerate(fit.names) if al.drift_significant[k]]
    if drift_rows:
        chosen.append("sensor_drift")
    final = chosen_fit or none
    verdict = explanation(none.evaluation.rss, final.evaluation.rss, rss_noise, rows, cells, chosen_fit is not None)
    if verdict["verdict"] == "unexplained":
        chosen.insert(0, "unexplained")
    chosen = chosen or ["none"]
    # significant offsets and drifts are found effects: the nominal's misfit keeps them
    found = np.array(al.offset_significant) | np.array(al.drift_significant, bool)
    off_insig = np.where(found, 0.0, al.offsets)
    m_none = none.evaluation.m * none.evaluation.gains[:, None]  # aligned: with the load factor
    wall = time.perf_counter() - t_wall
    result = {
        "scenario": sc.source, "recording": recording_name or (str(recording) if not hasattr(recording, "columns") else "<frame>"),
        "alignment": {**al.to_dict(fit),
                      "nrmse_nominal_unaligned": float(np.mean(fit_rec.nrmse(raw))),
                      "nrmse_aligned": float(np.mean(fit.nrmse(m_none, al.offsets))),
                      "load_factor": none.evaluation.load_factor, "load_tolerance": load_tolerance,
                      "nrmse_noise_floor": float(np.mean(noise_nrmse)),
                      "compared_band_hz": [0.0, fit.f_cut_hz], "fit_rate_hz": fit.fs_hz,
                      "calibration_solver": {"dt_s": settings.dt_s, "max_frequency_hz": settings.max_frequency_hz}},
        "features": feats,
        "explained": verdict,
        "mismatch": [{k: c[k] for k in ("sensor", "window", "t_start_s", "t_end_s", "band", "band_hz", "significance", "z", "significant",
                                         "residual_rms", "noise_rms")} for c in cells],
        "shortlist": [{"candidate": k, "reason": why} for k, why in short],
        "hypotheses": [_public(r) for r in rows] + offset_rows + drift_rows,
        "second_step": [_public(r) for r in steps],
        "chosen": chosen,
        "chosen_terms": [{"effect": c.kind, "key": c.key, "parameters": {**v, **({"sensor": c.sensor} if c.sensor else {})}}
                         for c, v in (chosen_fit.terms if chosen_fit else []) if c.kind != "speed"],
        "speed_m_per_s_final": _final_speed(chosen_fit, v_none),
        "load_factor_final": final.evaluation.load_factor,
        "nrmse": {"nominal_aligned": float(np.mean(fit_rec.nrmse(m_none, off_insig))),
                  "calibrated": float(np.mean(fit.nrmse(final.evaluation.m * final.evaluation.gains[:, None], al.offsets))),
                  "noise_floor": float(np.mean(noise_nrmse)),
                  "per_sensor": {nm: {"nominal": float(a), "calibrated": float(b), "noise": float(c_)} for nm, a, b, c_ in
                                 zip(fit.names, fit_rec.nrmse(m_none, off_insig),
                                     fit.nrmse(final.evaluation.m * final.evaluation.gains[:, None], al.offsets), noise_nrmse)}},
        "selection": {"criterion": selection_criterion(), "delta_bic_min": DELTA_BIC, "named_share_min": MIN_NAMED_SHARE,
                      "signature_group_min_excess": SIGNATURE_GROUP_MIN_EXCESS,
                      "signature_group_min_ratio": SIGNATURE_GROUP_MIN_RATIO, "unexplained_min_excess": UNEXPLAINED_MIN_EXCESS,
                      "free_vibration_cut_min": MIN_EXCESS_CUT,
                      "noise_share_min": MIN_NOISE_SHARE, "n_samples": n, "n_eff_baseline": n_eff0},
        "wall_time_s": wall,
        "calibrated_on": (f"Dask cluster at {client.scheduler.address}" if client is not None
                          else f"{workers} local worker process{'es' if workers > 1 else ''}"),
        "simulations": count_simulations(al.n_runs, fitted, [r["_fit"] for r in steps], polish_sims),
    }
    cal_sc = calibrated_scenario(sc, al, final, ctx, fit, v_none)
    result["_arrays"] = {"t": fit.t, "y": yo, "nominal": m_none, "calibrated": final.evaluation.m * final.evaluation.gains[:, None],
                         "names": fit.names, "quantities": fit.quantities, "t_on": t_on, "t_off": t_off, "cells": cells,
                         "bands": [b.name for b in bands]}
    result["_calibrated_scenario"] = cal_sc
    result["_bridge_length_m"] = sc.total_length_m
    result["sentences"] = sentences(result, fit)
    if out_dir is not None:
        from .report import write_outputs

        prog.stage(STAGES[5])
        write_outputs(result, out_dir, plots=plots)
    return result


def second_candidates(first: Fitted, none: Fitted, rows: list[dict], n: int) -> list[dict]:
    """The ``n`` rows whose own calibrated change of the model best matches what ``first``
    left: the residual share a least-squares multiple of each row's change δ = r_none − r_row
    would remove from the remainder R₁ = r_first, ⟨R₁, δ⟩² / (⟨δ, δ⟩ ⟨R₁, R₁⟩) — no simulation;
    a linearisation about each row's first-stage parameters, used only to choose what to
    calibrate on top of the first (the candidates that fit the nominal's misfit best are not
    those that fit the first effect's remainder) [-]."""
    r1 = first.evaluation.r.ravel()
    rr = float(r1 @ r1) or 1e-30

    def share(r):
        d = (none.evaluation.r - r["_fit"].evaluation.r).ravel()
        dd = float(d @ d)
        return float(r1 @ d) ** 2 / (dd * rr) if dd > 0 else 0.0

    scored = sorted(((share(r), i) for i, r in enumerate(rows)), reverse=True)
    return [rows[i] for s, i in scored[:n] if s > 0.0]


def locate_mismatch(cells: list[dict], n: int = 6) -> list[dict]:
    """Where the misfit lives: the significant atlas cells grouped by window and band, the
    groups ranked by their summed significance z, with their sensors, time window [s] and
    band [Hz] (at most ``n``)."""
    by: dict = {}
    for c in cells:
        if c["significant"]:
            g = by.setdefault((c["window"], c["band"]), {"window": c["window"], "band": c["band"], "band_hz": c["band_hz"],
                                                         "t_start_s": c["t_start_s"], "t_end_s": c["t_end_s"], "sensors": [],
                                                         "z_sum": 0.0, "max_rms_over_noise": 0.0})
            g["sensors"].append(c["sensor"])
            g["z_sum"] += float(min(c["z"], 1e6))
            g["max_rms_over_noise"] = max(g["max_rms_over_noise"], float(c["significance"]))
    return sorted(by.values(), key=lambda g: -g["z_sum"])[:n]


def explanation(rss_none: float, rss_final: float, rss_noise: float, rows: list[dict], cells: list[dict], named: bool) -> dict:
    """How much of the misfit above the noise the chosen effects explain, and the verdict.

    ``share_explained`` = (RSS_aligned − RSS_final) / (RSS_aligned − RSS_noise) [-];
    ``excess_over_noise`` = (RSS_aligned − RSS_noise) / RSS_noise and ``remaining_over_noise``
    the same after the chosen effects [-].  ``verdict``: "named" when an effect passed the
    gates (:func:`_row`), else "unexplained" when the excess is at least
    :data:`UNEXPLAINED_MIN_EXCESS` (model-form error not in the vocabulary), else "none"
    (the nominal model stands).  ``where``: :func:`locate_mismatch`; ``resembles``: the
    single candidate that removed the largest share, and the gates it failed."""
    excess0 = rss_none - rss_noise
    share = (rss_none - rss_final) / excess0 if excess0 > 0 else 0.0
    ratio = excess0 / max(rss_noise, 1e-300)
    verdict = "named" if named else ("unexplained" if ratio >= UNEXPLAINED_MIN_EXCESS else "none")
    phys = [r for r in rows if r["effect"] != "sensor_offset"]
    best = max(phys, key=lambda r: r["excess_misfit_removed"]) if phys else None
    return {"verdict": verdict, "share_explained": float(share), "excess_over_noise": float(ratio),
            "remaining_over_noise": float((rss_final - rss_noise) / max(rss_noise, 1e-300)),
            "rss_aligned": float(rss_none), "rss_final": float(rss_final), "rss_noise": float(rss_noise),
            "where": locate_mismatch(cells),
            "resembles": None if best is None else {"candidate": best["key"], "share": float(best["excess_misfit_removed"]),
                                                     "parameters": best["parameters"], "failed": best["rejected_because"]}}


def _final_speed(f, default: float) -> float:
    for c, v in (f.terms if f else []):
        if c.kind in ("speed", "speed_change"):
            return float(v["speed_m_per_s"])
    return float(default)


def selection_criterion() -> str:
    """The acceptance rules of :func:`_row`, as recorded in diagnosis.json (all of them)."""
    return (f"BIC with effective sample size n_eff = sum n/tau_int; accept an effect if dBIC > {DELTA_BIC:g} "
            f"and it removes >= {100 * MIN_NAMED_SHARE:.0f} % of the misfit above the noise floor (RSS - RSS_noise; "
            "a second effect: of what the first left) "
            f"and every sensor-type x window group holding >= {100 * SIGNATURE_GROUP_MIN_EXCESS:.0f} % of that misfit "
            f"sees >= {SIGNATURE_GROUP_MIN_RATIO:g} x the effect's share removed "
            f"and the misfit it removes is >= {MIN_NOISE_SHARE:g} x the noise's own RSS (MIN_NOISE_SHARE); "
            f"nothing accepted while the misfit above the noise is >= {UNEXPLAINED_MIN_EXCESS:g} x the noise's RSS: "
            "'unexplained' (model-form error not in the vocabulary); "
            f"damping and added mass must also remove >= {100 * MIN_EXCESS_CUT:.0f} % of the excess misfit of the "
            "free vibration after the train has left; the calibration must have succeeded; "
            "when none is accepted alone, the best that fails only the group consistency may be named with a second "
            "effect if the second passes these rules on what the first left and the pair passes them against the nominal")


def count_simulations(n_align: int, fitted, second_step, polish_sims: int) -> int:
    """Every simulation of a diagnosis: the alignment's, the baseline's 2, each shortlisted
    candidate's calibration, the refine run of the chosen one and the second-step fits."""
    return int(n_align + 2 + sum(f.n_sims for f in fitted) + sum(f.n_sims for f in second_step) + polish_sims)


def signature_groups(fit, t_on: float, t_off: float) -> list[tuple[str, list, np.ndarray]]:
    """The groups in which an effect's share of the misfit is checked for consistency:
    sensor type (static: displacement, strain, stress; acceleration) × window (on the span,
    free vibration after the last axle has left; the approach carries no model response).
    Returns (name, channel rows, time mask) for every group with channels and samples."""
    kinds = {"static": [k for k, q in enumerate(fit.quantities) if q in ("displacement", "strain", "stress")],
             "acceleration": [k for k, q in enumerate(fit.quantities) if q == "acceleration"]}
    wins = {"on_span": (fit.t >= t_on) & (fit.t < t_off), "free_vibration": fit.t >= t_off}
    return [(f"{kn}/{wn}", rows, mask) for kn, rows in kinds.items() for wn, mask in wins.items() if rows and mask.sum() >= 8]


def group_shares(r0: np.ndarray, r1: np.ndarray, fit, al, groups) -> list[dict]:
    """Per group (:func:`signature_groups`): the fraction of the baseline's misfit above the
    noise that lives there, ``excess_fraction`` = max(RSS0_g − RSS_noise_g, 0) / Σ_g, and the
    share of it the hypothesis removes, ``share`` = (RSS0_g − RSS1_g) / (RSS0_g − RSS_noise_g),
    with RSS_noise_g = n_g · Σ_rows (σ_k / range_k)² (the same range weighting as the
    residuals; σ_k from the alignment), None where the group's misfit is within its noise [-]."""
    out = []
    for name, rows, mask in groups:
        noise = float(mask.sum() * np.sum((al.noise_std[rows] / fit.scale[rows]) ** 2))
        a = float(np.sum(r0[np.ix_(rows, mask)] ** 2))
        b = float(np.sum(r1[np.ix_(rows, mask)] ** 2))
        # a group whose misfit is within the noise has no share to speak of (None)
        out.append({"group": name, "excess": max(a - noise, 0.0), "share": (a - b) / (a - noise) if a > noise else None})
    tot = sum(g["excess"] for g in out) or 1e-30
    for g in out:
        g["excess_fraction"] = g.pop("excess") / tot
    return out


def groups_consistent(by_group: list[dict], share: float) -> bool:
    """Whether an effect's share is consistent across sensor types and windows: every group
    holding ≥ :data:`SIGNATURE_GROUP_MIN_EXCESS` of the misfit above the noise sees at least
    :data:`SIGNATURE_GROUP_MIN_RATIO` × ``share`` of its own removed (an effect that fits the
    accelerations while the statics, or the free vibration, get no better is not the physics
    of the whole recording) [-]."""
    return all(g["share"] >= SIGNATURE_GROUP_MIN_RATIO * share for g in by_group if g["excess_fraction"] >= SIGNATURE_GROUP_MIN_EXCESS)


def _row(f: Fitted, ref: Fitted, n, n_eff, rss_noise, fit, al, why, free_mask=None, groups=()) -> dict:
    rss0, rss1 = ref.evaluation.rss, f.evaluation.rss
    dk = f.k - ref.k
    score = bic(rss0, n, n_eff, ref.k) - bic(rss1, n, n_eff, f.k)
    excess0 = max(rss0 - rss_noise, 1e-30)
    cut = (rss0 - rss1) / excess0
    c, v = [(cc, vv) for cc, vv in f.terms if cc.kind != "speed"][-1]
    nb = float(np.mean(fit.nrmse(ref.evaluation.m * ref.evaluation.gains[:, None], al.offsets)))
    na = float(np.mean(fit.nrmse(f.evaluation.m * f.evaluation.gains[:, None], al.offsets)))
    signature_ok, free_cut = True, None
    if c.kind in ("damping", "added_mass") and free_mask is not None:
        # bridge damping shows in the free decay after the train has left (docs/diagnosis.md, signature table); a
        # misfit that damping removes only while the train is on the span is vehicle interaction
        noise_free = free_mask.sum() * float(np.sum((al.noise_std / fit.scale) ** 2))
        r0 = float(np.sum(ref.evaluation.r[:, free_mask] ** 2))
        r1 = float(np.sum(f.evaluation.r[:, free_mask] ** 2))
        free_cut = (r0 - r1) / max(r0 - noise_free, 1e-30)
        signature_ok = free_cut >= MIN_EXCESS_CUT
    by_group = group_shares(ref.evaluation.r, f.evaluation.r, fit, al, groups)
    consistent = groups_consistent(by_group, cut)
    fails = []
    if score <= DELTA_BIC:
        fails.append(f"dBIC {score:.1f} <= {DELTA_BIC:g}")
    if cut < MIN_NAMED_SHARE:
        fails.append(f"explains {100 * cut:.0f} % of the misfit above the noise (< {100 * MIN_NAMED_SHARE:.0f} %)")
    if (rss0 - rss1) < MIN_NOISE_SHARE * rss_noise:
        fails.append(f"removes {(rss0 - rss1) / max(rss_noise, 1e-30):.2f} x the noise's RSS (< {MIN_NOISE_SHARE:g})")
    if not consistent:
        fails += [f"{g['group']} holds {100 * g['excess_fraction']:.0f} % of the misfit and gets {100 * g['share']:.0f} % of it removed"
                  for g in by_group if g["excess_fraction"] >= SIGNATURE_GROUP_MIN_EXCESS and g["share"] < SIGNATURE_GROUP_MIN_RATIO * cut]
    if not signature_ok:
        fails.append(f"does not remove {100 * MIN_EXCESS_CUT:.0f} % of the free vibration's misfit above its noise")
    if not f.evaluation.ok:
        fails.append("calibration failed")
    # every gate but the consistency across groups
    gates = (score > DELTA_BIC and cut >= MIN_NAMED_SHARE and (rss0 - rss1) >= MIN_NOISE_SHARE * rss_noise
             and f.evaluation.ok and signature_ok)
    return {"effect": c.kind, "key": c.key, "parameters": {**v, **({"sensor": c.sensor} if c.sensor else {})},
            "free_vibration_excess_removed": free_cut, "signature_consistent": signature_ok,
            "location_m": location_m(c, v), "nrmse_before": nb, "nrmse_after": na, "score": float(score),
            "delta_k": dk, "excess_misfit_removed": float(cut), "simulations": f.n_sims, "calibration_wall_s": f.wall_s,
            "reason": why, "all_terms": [{"effect": cc.kind, "parameters": vv} for cc, vv in f.terms],
            "misfit_removed_vs_noise": float((rss0 - rss1) / max(rss_noise, 1e-30)),
            "share_by_group": by_group,
            "signature_groups_consistent": consistent, "rejected_because": fails,
            "_accept": bool(gates and consistent),
            # passes every gate but the consistency across groups: possibly one of two effects (_pipeline)
            "_near_miss": bool(gates and not consistent), "_fit": f,
            "_keys": [cc.key for cc, _ in f.terms]}


def _offset_row(k, name, fit, al, none):
    off0 = al.offsets.copy()
    off0[k] = 0.0
    m = none.evaluation.m * none.evaluation.gains[:, None]  # the aligned nominal (load factor in)
    nb = float(np.mean(fit.nrmse(m, off0)))
    na = float(np.mean(fit.nrmse(m, al.offsets)))
    return {"effect": "sensor_offset", "key": f"sensor_offset:{name}", "parameters": {"sensor": name, "offset": float(al.offsets[k])},
            "location_m": None, "nrmse_before": nb, "nrmse_after": na, "score": float("inf"),
            "reason": "estimated in the alignment from the quiet approach (the model reads zero there)"}


def _drift_row(k, name, fit_rec, al, none) -> dict:
    """The hypothesis row of a drifting sensor (:func:`~trainbridge.diagnosis.align.estimate_drift`):
    its rate and offset at ``t_ref_s`` (recording clock), the drift over the recording,
    absolute [sensor unit] and as a fraction of the channel's range [-], and the mean NRMSE
    of the aligned nominal with this drift (and its offset) left in and taken off [-]."""
    off = al.offsets
    m = none.evaluation.m * none.evaluation.gains[:, None]
    line = al.drift_line(fit_rec.t)
    keep = np.zeros_like(line)
    keep[k] = line[k]
    off0 = off.copy()
    off0[k] = 0.0
    nb = float(np.mean(fit_rec.nrmse(m + line - keep, off0)))
    na = float(np.mean(fit_rec.nrmse(m + line, off)))
    return {"nrmse_before": nb, "nrmse_after": na,"effect": "sensor_drift", "key": f"sensor_drift:{name}",
            "parameters": {"sensor": name, "rate_per_s": float(al.drift_rate[k]), "offset": float(off[k]),
                           "t_ref_s": float(al.drift_t_ref_s)},
            "drift_over_recording": float(al.drift_rate[k] * (fit_rec.t[-1] - fit_rec.t[0])),
            "drift_over_range": float(abs(al.drift_rate[k]) * (fit_rec.t[-1] - fit_rec.t[0]) / fit_rec.scale[k]),
            "location_m": None, "score": float("inf"),
            "reason": "estimated in the alignment: the reading changes between the quiet approach and the settled end "
                      "(" + al.drift_note + "), where the model reads no static response"}


def _public(r: dict) -> dict:
    return {k: v for k, v in r.items() if not k.startswith("_")} | {"accepted": r["_accept"]}


def calibrated_scenario(sc: Scenario, al, final: Fitted, ctx: Context, fit, v_default: float) -> Scenario:
    """The user's scenario (own solver settings) with the aligned speed and clock, the chosen
    effects and the significant sensor offsets: ``trainbridge run`` on it reproduces the
    recording on the recording's clock."""
    from .candidates import apply

    v = al.speed_m_per_s
    v = _final_speed(final, v_default)
    tau = final.evaluation.tau_s
    out = sc.with_value("train.speed_m_per_s", float(v))
    out = out.with_value("train.load_factor", float(sc["train"]["load_factor"] * final.evaluation.load_factor))
    lead = sc["train"]["lead_in_m"] + v * tau
    shift = v * tau if lead >= 0 else -sc["train"]["lead_in_m"]
    lead_old = sc["train"]["lead_in_m"]
    out = out.with_value("train.lead_in_m", float(max(lead, 0.0)))
    reach_old = lead_old + float(build_train(sc).axle_offsets_m[-1]) + 1.0
    for c, vals in final.terms:
        vals = dict(vals)
        if c.kind in ("wheel_flat", "wheel_impact"):
            vals["phase_m"] = float((vals["phase_m"] + shift) % (2 * np.pi * ctx.wheel_radius_m))
        n_irr = len(out["effects"].get("track_irregularity") or [])
        out = apply(out, c, vals, ctx)
        if c.kind == "track_irregularity":  # keep the profile fixed in space: x_start at the old lead-in start
            d = out.data
            for e in d["effects"]["track_irregularity"][n_irr:]:
                e["x_start_m"] = -reach_old
            out = Scenario(d, out.source, out.base_dir)
        if c.kind == "sensor_gain":
            out = out.with_effect("sensor_gain", {"sensor": c.sensor, "gain": vals["gain"], "label": "diagnosis"}, replace=False)
    # the calibrated run's clock is the recording's, less what the lead-in could not absorb
    tau_left = tau - shift / v if v > 0 else 0.0
    for k, nm in enumerate(fit.names):
        if al.offset_significant[k]:
            out = out.with_effect("sensor_offset", {"sensor": nm, "offset": float(al.offsets[k]), "label": "diagnosis"}, replace=False)
        if al.drift_significant[k]:
            out = out.with_effect("sensor_drift", {"sensor": nm, "offset": float(al.offsets[k]), "rate_per_s": float(al.drift_rate[k]),
                                                   "t_ref_s": float(al.drift_t_ref_s - tau_left), "label": "diagnosis"}, replace=False)
    t_need = float(fit.t[-1])
    tr = build_train(out)
    if tr.time_all_off_s() + sc["solver"]["tail_s"] < t_need and sc["solver"]["end_time_s"] <= 0:
        out = out.with_value("solver.end_time_s", t_need)
    d = out.data
    d["meta"]["name"] = sc["meta"]["name"] + "_calibrated"
    d["meta"]["description"] = ("calibrated by trainbridge diagnose: " + ", ".join(c.key for c, _ in final.terms)) if final.terms else \
        "aligned by trainbridge diagnose (no physics added)"
    return Scenario(d, out.source, out.base_dir)


def _fmt(kind, p, ctx_len=None):
    if kind == "stiffness_loss":
        return f"a {100 * p['fraction']:.0f} % loss of bending stiffness over {p.get('length_m', ctx_len):.1f} m centred {p['centre_m']:.1f} m from the first support"
    if kind == "elastic_bearings":
        return f"bearings that are vertically flexible, about {p['stiffness_N_per_m'] / 1e6:.0f} MN/m each, instead of rigid"
    if kind == "rotational_restraint":
        return f"partial fixity at the supports, a rotational restraint of about {p['stiffness_N_m_per_rad'] / 1e6:.0f} MN·m/rad"
    if kind == "added_mass":
        return f"about {p['mass_per_length_kg_per_m']:.0f} kg/m of mass the model does not carry (wet ballast, extra track or finishes)"
    if kind == "damping":
        return f"a damping ratio of {100 * p['ratio']:.2f} % instead of the assumed value"
    if kind == "speed_change":
        verb = "braking" if p["acceleration_m_per_s2"] < 0 else "accelerating"
        return f"the train {verb} at {abs(p['acceleration_m_per_s2']):.2f} m/s² from {p['speed_m_per_s'] * 3.6:.1f} km/h as it crosses"
    if kind == "sensor_gain":
        return f"a calibration error of sensor {p.get('sensor', '?')}: it reads {p['gain']:.3f} times the true value"
    if kind == "ballast_load_spreading":
        return f"axle loads spread over about {p['length_m']:.1f} m by rail, sleepers and ballast"
    if kind == "track_transition":
        return (f"a rail that runs on over the bridge ends, bending over about {p['length_m']:.1f} m to the approach, "
                "instead of kinking at the joints")
    if kind == "track_irregularity" and "harmonics" in p:
        h = np.asarray(p["harmonics"], float)
        top = h[int(np.argmax(h[:, 1]))]
        return (f"a track irregularity of unknown shape: {len(h)} harmonics of {h[-1, 0]:.1f}-{h[0, 0]:.1f} m, "
                f"rms {1e3 * np.sqrt(0.5 * np.sum(h[:, 1] ** 2)):.2f} mm, the largest {1e3 * top[1]:.2f} mm at {top[0]:.1f} m")
    if kind == "track_irregularity":
        return f"a track irregularity of wavelength {p['wavelength_m']:.1f} m and amplitude {1e3 * p['amplitude_m']:.2f} mm"
    if kind == "wheel_flat":
        return f"a wheel flat of about {1e3 * p['depth_m']:.2f} mm depth on the leading wheelset"
    if kind == "wheel_impact":
        from .candidates import IMPACT_DURATION_S

        return (f"an impact on the leading wheelset once per wheel revolution, an impulse of about "
                f"{p['force_N'] * IMPACT_DURATION_S / 2:.0f} N·s ({p['force_N'] / 1e3:.0f} kN over an assumed "
                f"{1e3 * IMPACT_DURATION_S:.0f} ms)")
    if kind == "vehicle_bridge_interaction":
        return "the vehicles' own suspension dynamics (vehicle-bridge interaction), which the moving-force model leaves out"
    return kind


def _where_text(where: list[dict], n: int = 3) -> str:
    """The located mismatch (:func:`locate_mismatch`) in words."""
    parts = [f"{g['band'].replace('_', ' ')} band ({g['band_hz'][0]:.1f}-{g['band_hz'][1]:.1f} Hz) {g['window'].replace('_', ' ')} "
             f"({g['t_start_s']:.1f}-{g['t_end_s']:.1f} s) on {', '.join(g['sensors'])}" for g in where[:n]]
    return "; ".join(parts) if parts else "no single atlas cell (spread thinly over all of them)"


def verdict_sentence(result: dict) -> str:
    """The first sentence of every diagnosis: how much of the misfit above the noise its
    chosen effects explain — or that it is model-form error not in the vocabulary, or that
    the nominal model stands."""
    e = result["explained"]
    res = e["resembles"]
    other = [f for f in (res["failed"] if res else []) if not f.startswith("explains ")]
    if res and res["share"] > 0:
        like = (f"; the closest candidate, {res['candidate']}, would explain {100 * res['share']:.0f} % of it"
                + (f" (and fails: {other[0]})" if other else ""))
    else:
        like = "; no candidate reduces it"
    if e["verdict"] == "unexplained":
        return (f"Model-form error not in my vocabulary: after alignment the misfit above the noise is {e['excess_over_noise']:.1f} "
                f"times the noise's own and no candidate explains at least {100 * MIN_NAMED_SHARE:.0f} % of it consistently "
                f"across sensor types and windows. It lives in the {_where_text(e['where'])}{like}.")
    if e["verdict"] == "none":
        return (f"No physics is named and the nominal model (after alignment) stands: the misfit above the noise is "
                f"{e['excess_over_noise']:.2f} times the noise's own, below the {UNEXPLAINED_MIN_EXCESS:g} at which it would be "
                f"model-form error not in my vocabulary{like}.")
    kinds = [t["effect"] for t in result["chosen_terms"]]
    out = (f"The chosen effect{'s' if len(kinds) > 1 else ''} ({', '.join(kinds)}) explain{'' if len(kinds) > 1 else 's'} "
           f"{100 * e['share_explained']:.0f} % of the misfit above the noise (which was {e['excess_over_noise']:.1f} times the "
           "noise's own).")
    if e["remaining_over_noise"] >= UNEXPLAINED_MIN_EXCESS:
        out += (f" What is left, {e['remaining_over_noise']:.1f} times the noise's own misfit, is model-form error not in my "
                "vocabulary.")
    return out


def sentences(result: dict, fit) -> list[str]:
    """Plain sentences for a bridge engineer, led by :func:`verdict_sentence`."""
    a = result["alignment"]
    v = result["speed_m_per_s_final"]
    out = [verdict_sentence(result)]
    if not a.get("noise_estimated", True):
        out.append("The noise could not be estimated (" + a["noise_estimated_from"] + "): the shares above are relative to a "
                   "level that holds model error, so they overstate what is explained.")
    elif a["noise_estimated_from"] != QUIET_APPROACH:
        out.append("There is no quiet approach; the noise was estimated from the " + a["noise_estimated_from"] + ".")
    out.append(f"The recording was first aligned with the model: its clock is offset by {a['time_offset_s']:+.3f} s and the train ran at "
               f"{v * 3.6:.1f} km/h, {100 * (v / a['speed_nominal_m_per_s'] - 1):+.1f} % from the nominal {a['speed_nominal_m_per_s'] * 3.6:.1f} km/h"
               f" (alignment alone: {a['speed_m_per_s'] * 3.6:.1f} km/h; refitted with the chosen physics).")
    feats = result["features"]
    if feats.get("f1_change") is not None:
        out.append(f"The first frequency reads {feats['f1_recording_hz']:.3f} Hz against the model's {feats['f1_model_free_hz']:.3f} Hz "
                   f"({100 * feats['f1_change']:+.1f} %, {feats['f1_method'].replace('_', ' ')}; "
                   f"noise std {100 * feats['f1_sigma_rel']:.2f} %).")
    else:
        out.append("The first frequency could not be identified from the recording (" + (feats.get("f1_note") or "no estimate") + ").")
    lam = result.get("load_factor_final", 1.0)
    if abs(lam - 1.0) >= 0.005:
        out.append(f"The train is {100 * abs(lam - 1):.1f} % {'heavier' if lam > 1 else 'lighter'} than the scenario says "
                   f"(load factor {lam:.3f}, fitted as a confounder within ± {100 * a['load_tolerance']:.0f} %: "
                   "the bridge responds in proportion to the axle loads)"
                   + (", at the bound: check the train's weight." if abs(lam - 1) >= 0.999 * a["load_tolerance"] else "."))
    offs = [n for n, c in a["channels"].items() if c["offset_significant"]]
    if offs:
        out.append("Sensors " + ", ".join(offs) + " have a zero offset (they do not read zero before the train arrives); it was removed.")
    drifts = [f"{n} ({c['drift_rate_per_s']:+.3g} per s)" for n, c in a["channels"].items() if c.get("drift_significant")]
    if drifts:
        out.append("These sensors drift during the recording (they read differently before the train arrives and after it "
                   "has gone, when a linear elastic bridge carries no static load, and taking a linear drift off improves "
                   "their whole record): " + ", ".join(drifts) + "; the drift was taken off before any physics was fitted. "
                   "A set the bridge keeps after the passage (friction at the bearings) would read alike: check the sensors' "
                   "temperature record.")
    outl = [f"{n} ({c['gain_free_fit']:.3f})" for n, c in a["channels"].items() if c["gain_outlier"]]
    if outl:
        out.append("Scaled against the model, these channels disagree with the others: " + ", ".join(outl) + ".")
    sig = [c for c in result["mismatch"] if c["significant"]]
    if not sig:
        out.append("After alignment, no part of the recording differs from the model by more than its noise.")
    else:
        by = {}
        for c in sig:
            by.setdefault((c["window"], c["band"]), set()).add(c["sensor"])
        parts = [f"{b.replace('_', ' ')} band {w.replace('_', ' ')} ({len(s)} sensor{'s' if len(s) > 1 else ''})" for (w, b), s in by.items()]
        out.append("The model misses the recording above the noise in: " + "; ".join(parts[:8]) + ".")
    terms = result["chosen_terms"]
    if terms:
        zl = None
        descr = []
        for t in terms:
            p = t["parameters"]
            if t["effect"] == "stiffness_loss":
                from .candidates import ZONE_FRACTION
                zl = ZONE_FRACTION * result["_bridge_length_m"] if "_bridge_length_m" in result else 0.0
            descr.append(_fmt(t["effect"], p, zl))
        n = result["nrmse"]
        out.append("The model leaves out " + " and ".join(descr) + ". With it, the misfit drops from "
                   f"{100 * n['nominal_aligned']:.2f} % to {100 * n['calibrated']:.2f} % of the signal range (noise alone: {100 * n['noise_floor']:.2f} %).")
    return out

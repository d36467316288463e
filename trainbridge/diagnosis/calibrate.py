"""Calibration of hypotheses by simulation.

A hypothesis is a list of terms (candidate, parameter values).  Its residual is the
recording minus the aligned model, offset-corrected and divided by each channel's range,
on the band-limited fit grid — the same quantity the NRMSE reports.  Continuous parameters
are fitted with bounded ``scipy.optimize.least_squares`` (trust-region reflective) after a
coarse scan of the first parameter; sensor gains are closed-form; the harmonic track
irregularity is fitted by variable projection (amplitude and phase linear, wavelength scanned).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import optimize

from ..errors import TrainbridgeError
from ..scenario import Scenario
from .candidates import IRREGULARITY_MAX_AMPLITUDE_M, Candidate, Context, Param, apply, profile_wavelengths_m
from .model import FitData, SimSettings, predict
from .signals import effective_sample_size


#: simulation budget of a wheel-flat calibration (its runs resolve the impact: slow) [-]
FLAT_MAX_SIMS = 14
#: runs a switched candidate (vehicle-bridge interaction) takes at most to refit the speed [-]
SWITCH_EXTRA_SIMS = 12
#: most evaluations of the bounded wavelength search of a harmonic irregularity (2 runs each) [-]
HARMONIC_SEARCH_ITER = 8
#: runs of the joint least-squares fit that follows the harmonic irregularity's projection [-]
HARMONIC_EXTRA_SIMS = 20


#: runs of the speed refit that follows the unknown-shape profile's projection [-]
PROFILE_SPEED_SIMS = 8
#: unit amplitude of the profile basis runs [m]
PROFILE_UNIT_M = 1.0e-3
#: a profile term whose response is below this fraction of the best-seen term's is not
#: fitted (in the generated case the 40 m and 20 m waves: 0.7 % and 5.4 %) [-]
PROFILE_MIN_OBSERVABILITY = 0.1
#: the regularisation path the fitted profile is run along: GCV's α and this many larger
#: ones, log-spaced up to PROFILE_PATH_MAX_ALPHA × σ₁² (σ₁ the largest singular value of the
#: sensitivity D) [-].  The sensitivities are linear; the passage is not at the amplitudes an
#: under-regularised fit asks for: on the independent simulator's random profile GCV's α (24.8
#: effective parameters) predicted RSS 0.40 and ran 2.66 (baseline 1.57), while α = 1e-2 σ₁²
#: (12.3 parameters, 0.51 mm rms) predicted 0.62 and ran 0.78 — so the profile is chosen by
#: its run, not by its prediction
PROFILE_PATH_POINTS = 5
PROFILE_PATH_MAX_ALPHA = 0.1


#: speed factors probed (without simulation) at every scan point of a calibration [-]
SPEED_PROBE_SCALES = 1.0 + np.arange(-0.05, 0.0501, 0.005)


class _Budget(Exception):
    pass


@dataclass
class Problem:
    """Everything a worker needs to evaluate hypotheses (picklable)."""

    base: Scenario
    fit: FitData
    settings: SimSettings
    tau_s: float
    offsets: np.ndarray
    ctx: Context
    #: the train load factor λ (``train.load_factor``) is profiled within 1 ± this [-]
    load_tolerance: float = 0.0


@dataclass
class Evaluation:
    """One evaluated hypothesis: residual r (n_ch × n, range-weighted), model m, τ, gains
    (per channel: the load factor, or a sensor's own gain where one is a term) and the
    profiled train load factor [-]."""

    r: np.ndarray
    m: np.ndarray
    tau_s: float
    gains: np.ndarray
    ok: bool = True
    load_factor: float = 1.0
    #: (RSS, speed factor) of the same run read at other speeds (:func:`_speed_probe`)
    speed_probe: tuple | None = None

    @property
    def rss(self) -> float:
        return float(np.sum(self.r**2))


@dataclass
class Fitted:
    """A calibrated hypothesis."""

    terms: list
    evaluation: Evaluation
    n_sims: int
    wall_s: float
    message: str = ""
    values_history: list = field(default_factory=list)

    @property
    def k(self) -> int:
        return sum(c.k for c, _ in self.terms)

    @property
    def key(self) -> str:
        return "+".join(c.key for c, _ in self.terms) or "none"


def scenario_of(p: Problem, terms: list) -> Scenario:
    sc = p.base
    for c, v in terms:
        sc = apply(sc, c, v, p.ctx)
    return sc


def evaluate(p: Problem, terms: list, speed_scales=None) -> Evaluation:
    """Simulate the hypothesis and form its residual, with the clock offset τ re-fitted within
    ± 0.3 s and the train load factor λ profiled in closed form.

    The bridge is linear, so a train whose every mass is λ times the model's (payload)
    loads it λ times as much: exactly for moving forces, to first order in the vehicle's own
    dynamics for sprung vehicles.  λ is therefore one least-squares gain common to all channels
    that carry no sensor-gain term, bounded to 1 ± ``p.load_tolerance`` — a confounder of
    the passage, like its speed, not physics of the bridge.

    With ``speed_scales`` (speed factors [-]) the evaluation also carries ``speed_probe``:
    see :func:`_speed_probe`."""
    fit = p.fit
    sc = scenario_of(p, terms)
    w = fit.weights()[:, None]
    try:
        pred = predict(sc, fit, p.settings, p.tau_s - 0.3)
    except TrainbridgeError:
        big = np.full_like(fit.y, 10.0)
        return Evaluation(big, np.zeros_like(fit.y), p.tau_s, np.ones(fit.n_channels), ok=False)
    gain_ch = [fit.names.index(c.sensor) for c, _ in terms if c.kind == "sensor_gain"]
    yo = fit.y - p.offsets[:, None]

    common = [k for k in range(fit.n_channels) if k not in gain_ch]

    def resid(tau, scale=1.0):
        m = pred.on_grid(fit.t, tau, scale)
        lam = 1.0
        if p.load_tolerance > 0 and common:
            mw, yw = m[common] * w[common], yo[common] * w[common]
            lam = float(np.clip(np.sum(yw * mw) / max(np.sum(mw * mw), 1e-300), 1 - p.load_tolerance, 1 + p.load_tolerance))
        g = np.full(fit.n_channels, lam)
        for k in gain_ch:
            g[k] = np.clip(np.dot(yo[k], m[k]) / max(np.dot(m[k], m[k]), 1e-300), 0.2, 5.0)
        return (yo - g[:, None] * m) * w, m, g

    # the clock offset is re-fitted for every hypothesis (cheap: no simulation); wider when
    # the speed itself is a parameter, since speed and clock offset trade off
    half = 0.3
    dt = 1.0 / fit.fs_hz
    grid = p.tau_s + np.arange(-half, half + 1e-12, dt)
    J = [float(np.sum(resid(t_)[0] ** 2)) for t_ in grid]  # global search: the misfit is multimodal in τ
    t_best = float(grid[int(np.argmin(J))])
    res = optimize.minimize_scalar(lambda t_: float(np.sum(resid(t_)[0] ** 2)), bounds=(t_best - dt, t_best + dt),
                                   method="bounded", options={"xatol": 0.01 * dt})
    tau = float(res.x)
    r, m, g = resid(tau)
    lam = float(g[common[0]]) if common else 1.0
    out = Evaluation(r, m, tau, g, load_factor=lam)
    if speed_scales is not None:
        out.speed_probe = _speed_probe(resid, grid, speed_scales)
    return out


def _speed_probe(resid, tau_grid, scales) -> tuple[float, float]:
    """(least RSS, speed factor s) of the prediction read at s times its speed
    (:meth:`Prediction.on_grid` ``time_scale``) with the clock offset searched on ``tau_grid``;
    s refined by a parabola through the best grid point and its neighbours.  No simulation:
    a cheap look at where the speed of a hypothesis wants to go."""
    J = np.array([min(float(np.sum(resid(t_, s_)[0] ** 2)) for t_ in tau_grid) for s_ in scales])
    i = int(np.argmin(J))
    s_best = float(scales[i])
    if 0 < i < len(scales) - 1:
        den = J[i - 1] - 2 * J[i] + J[i + 1]
        if den > 0:
            s_best += float(0.5 * (J[i - 1] - J[i + 1]) / den * (scales[1] - scales[0]))
    return float(J[i]), s_best


def sensor_gain(ev: Evaluation, k: int) -> float:
    """The gain of sensor ``k`` itself: its fitted channel gain over the load factor [-]."""
    return float(ev.gains[k] / ev.load_factor)


def _values_of(terms_params, x):
    out = {}
    for (ti, prm), xi in zip(terms_params, x):
        out.setdefault(ti, {})[prm.name] = prm.value(xi)
    return out


def _tracked_runner(p: Problem):
    """(start time, simulation counter, best-so-far record, evaluator of a term list that
    counts simulations and keeps the lowest-RSS terms)."""
    t0 = time.perf_counter()
    count = [0]
    best: dict = {"rss": np.inf}

    def run_terms(terms, speed_scales=None):
        count[0] += 1
        ev = evaluate(p, terms, speed_scales)
        if ev.rss < best["rss"]:
            best.update(rss=ev.rss, terms=[(c, dict(v)) for c, v in terms], ev=ev)
        return ev

    return t0, count, best, run_terms


def calibrate(p: Problem, fixed: list, cand: Candidate | None, max_sims: int = 40) -> Fitted:
    """Calibrate ``cand`` on top of ``fixed`` terms (whose continuous parameters are refitted
    jointly, starting from their values).  ``cand=None`` evaluates ``fixed`` as it is."""
    t0, count, best, run_terms = _tracked_runner(p)
    terms = [(c, dict(v)) for c, v in fixed]
    if cand is not None and cand.kind == "speed_change":
        terms = [(c, v) for c, v in terms if c.kind != "speed"]  # speed_change carries its own speed
    if cand is None:
        run_terms(terms)
        return Fitted(best["terms"], best["ev"], count[0], time.perf_counter() - t0)
    if cand.method == "switch":
        # the speed was aligned without the switched physics: refit it with the switch on
        best["start"] = _with_speed(p, terms, (cand, {}))
        run_terms(best["start"])
        return _refit(p, best, count, t0, min(max_sims, count[0] + SWITCH_EXTRA_SIMS), run_terms)
    if cand.method == "gain":
        run_terms(terms + [(cand, {})])
        ev = best["ev"]
        k = p.fit.names.index(cand.sensor)
        best["terms"][-1] = (cand, {"gain": sensor_gain(ev, k)})
        return _refit(p, best, count, t0, max_sims, run_terms)
    if cand.method == "harmonic":
        return _harmonic(p, terms, cand, best, count, t0, run_terms, max_sims)
    if cand.method == "flat":
        return _flat(p, terms, cand, best, count, t0, max_sims, run_terms)
    if cand.method == "profile":
        return _profile(p, terms, cand, best, count, t0, run_terms)
    # least squares: scan the first parameter on a small speed grid (the alignment's speed
    # was fitted without the missing physics and may be biased by a few per cent), then fit
    # all continuous parameters and the speed jointly
    start = {prm.name: prm.value(prm.x0) for prm in cand.params}
    has_speed = cand.kind in ("speed", "speed_change") or any(c.kind in ("speed", "speed_change") for c, _ in terms)
    sp = _speed_candidate(p)
    v_al = float(p.base["train"]["speed_m_per_s"])
    scanned, probes = [], []
    scales = None if has_speed else SPEED_PROBE_SCALES
    for s in cand.scan:
        v = dict(start)
        v[cand.params[0].name] = cand.params[0].value(s)
        ev = run_terms(terms + [(cand, v)], scales)
        scanned.append((ev.rss, v, v_al))
        if ev.speed_probe is not None:
            probes.append((ev.speed_probe[0], v, v_al * ev.speed_probe[1]))
    if probes:
        # the misfit is sharply multimodal in the speed (0.2 % off nearly tripled it), and the
        # aligned speed was fitted without the missing physics: rank the scan points by their
        # speed probe and run the two best at the speed each prefers
        probes.sort(key=lambda e: e[0])
        for _, v, v_p in probes[:2]:
            scanned.append((run_terms(terms + [(cand, v), (sp, {"speed_m_per_s": v_p})]).rss, v, v_p))
    v_start = v_al
    if scanned:
        _, start, v_start = min(scanned, key=lambda e: e[0])
    best["start"] = terms + [(cand, start)]
    if not has_speed:
        best["start"] = best["start"] + [(sp, {"speed_m_per_s": float(v_start)})]
    return _refit(p, best, count, t0, max_sims, run_terms)


def simulation_budget(cand: Candidate | str | None, max_sims: int) -> int:
    """The most simulations :func:`calibrate` (``cand`` a candidate, None: evaluate only) or
    :func:`refine` (``cand = "refine"``) takes with budget ``max_sims`` [-]: the budget, or the
    runs a method takes before it looks at the budget (its scan and speed probes), and the
    methods with budgets of their own: a switch (1 + :data:`SWITCH_EXTRA_SIMS`), a wheel flat
    (:data:`FLAT_MAX_SIMS`) and the harmonic irregularity (scan, search and joint fit)."""
    if cand is None:
        return 1
    if cand == "refine":
        return max(1, max_sims)
    if cand.method == "switch":
        return max(1, min(max_sims, 1 + SWITCH_EXTRA_SIMS))
    if cand.method == "gain":
        return max(1, max_sims)
    if cand.method == "harmonic":   # base, sine and cosine per wavelength, the search, the start, the fit
        return 1 + 2 * len(cand.scan) + 2 * HARMONIC_SEARCH_ITER + 1 + HARMONIC_EXTRA_SIMS
    if cand.method == "profile":    # base, sine and cosine per harmonic (n_params), the path's profiles, the speed refit
        return 1 + cand.n_params + PROFILE_PATH_POINTS + 1 + PROFILE_SPEED_SIMS
    if cand.method == "flat":       # base, unit flat and start before the budget
        return max(3, min(max_sims, FLAT_MAX_SIMS))
    return max(max_sims, len(cand.scan) + 2)   # least squares: scan and two speed-probe runs first


def refine(p: Problem, terms: list, max_sims: int = 30) -> Fitted:
    """Continue the joint least-squares fit of ``terms`` (all continuous parameters)."""
    t0, count, best, run_terms = _tracked_runner(p)
    run_terms(terms)
    best["start"] = [(c, dict(v)) for c, v in terms]
    return _refit(p, best, count, t0, max_sims, run_terms)


def _speed_candidate(p: Problem) -> Candidate:
    from .candidates import library

    return library(p.ctx)["speed"]


def _to_x(prm, value):
    x = np.log10(max(value, 1e-300)) if prm.log else value
    return float(np.clip(x, prm.lo, prm.hi))


def _refit(p, best, count, t0, max_sims, run_terms):
    """Joint bounded least squares over every continuous 'lsq' parameter of the terms."""
    terms = best.get("start") or best["terms"]
    tp = [(i, prm) for i, (c, _) in enumerate(terms) if c.method in ("lsq", "flat") for prm in c.params]
    if not tp:
        return Fitted(best["terms"], best["ev"], count[0], time.perf_counter() - t0)
    lo = np.array([prm.lo for _, prm in tp])
    hi = np.array([prm.hi for _, prm in tp])
    x0 = np.array([_to_x(prm, terms[i][1][prm.name]) for i, prm in tp])
    span = hi - lo
    u0 = 1.0 + (x0 - lo) / span

    def fun(u):
        if count[0] >= max_sims:
            raise _Budget
        vals = _values_of(tp, lo + (np.clip(u, 1.0, 2.0) - 1.0) * span)
        new = [(c, {**v, **vals.get(i, {})}) for i, (c, v) in enumerate(terms)]
        return run_terms(new).r.ravel()

    msg = ""
    try:
        res = optimize.least_squares(fun, np.clip(u0, 1.0, 2.0), bounds=(1.0, 2.0), diff_step=0.01,
                                     xtol=2e-3, ftol=1e-4, method="trf")
        msg = res.message
    except _Budget:
        msg = f"stopped at the budget of {max_sims} simulations (best point kept)"
    # closed-form gains of the best point
    out_terms = []
    for c, v in best["terms"]:
        if c.kind == "sensor_gain":
            v = {"gain": sensor_gain(best["ev"], p.fit.names.index(c.sensor))}
        out_terms.append((c, v))
    return Fitted(out_terms, best["ev"], count[0], time.perf_counter() - t0, msg)


def _harmonic(p, terms, cand, best, count, t0, run_terms, max_sims=40, a0=1e-3, extra_sims=HARMONIC_EXTRA_SIMS):
    """Variable projection for a harmonic irregularity r = A·sin(2πx/λ + φ): for each λ the
    responses to unit sine and cosine profiles are (nearly) linear in A cos φ and A sin φ.
    The projection's (λ, A, φ) then start a joint least-squares fit of λ, A, φ and the speed
    (the scan's λ resolution and the fixed speed bias A: a 5 % error of λ decorrelates the
    profile over the passage), with ``extra_sims`` more runs."""
    base = run_terms(terms)
    w = p.fit.weights()[:, None]

    def project(lam):
        e1 = run_terms(terms + [(cand, {"amplitude_m": a0, "wavelength_m": lam, "phase_rad": 0.0})])
        e2 = run_terms(terms + [(cand, {"amplitude_m": a0, "wavelength_m": lam, "phase_rad": np.pi / 2})])
        d1 = ((e1.m - base.m) * w).ravel()
        d2 = ((e2.m - base.m) * w).ravel()
        A = np.vstack([d1, d2]).T
        coef, *_ = np.linalg.lstsq(A, base.r.ravel(), rcond=None)
        rss = float(np.sum((base.r.ravel() - A @ coef) ** 2))
        return rss, coef

    scan = [(s, *project(10.0**s)) for s in cand.scan]
    i = int(np.argmin([s[1] for s in scan]))
    lo = scan[max(i - 1, 0)][0]
    hi = scan[min(i + 1, len(scan) - 1)][0]
    cache = {}

    def J(s):
        cache[s] = project(10.0**s)
        return cache[s][0]

    if hi > lo:
        res = optimize.minimize_scalar(J, bounds=(lo, hi), method="bounded", options={"xatol": 0.005, "maxiter": HARMONIC_SEARCH_ITER})
        s_best = float(res.x) if res.fun < scan[i][1] else scan[i][0]
    else:
        s_best = scan[i][0]
    coef = cache[s_best][1] if s_best in cache else scan[i][2]
    amp = float(a0 * np.hypot(*coef))
    phase = float(np.arctan2(coef[1], coef[0]))
    lam, a_max = cand.params[0], cand.params[1].hi
    values = {"amplitude_m": min(amp, a_max), "wavelength_m": 10.0**s_best, "phase_rad": phase}
    best["rss"] = np.inf  # the final hypothesis is the real run, not the projections
    local = replace(cand, method="lsq", params=(
        Param("wavelength_m", max(s_best - 0.06, lam.lo), min(s_best + 0.06, lam.hi), s_best, log=True),
        Param("amplitude_m", 0.0, min(max(3.0 * values["amplitude_m"], 1e-4), a_max), values["amplitude_m"]),
        Param("phase_rad", phase - np.pi, phase + np.pi, phase)))
    best["start"] = _with_speed(p, terms, (local, values))
    run_terms(best["start"])
    fitted = _refit(p, best, count, t0, count[0] + extra_sims, run_terms)
    fitted.message = f"wavelength scan over {len(cand.scan)} values, then joint least squares: {fitted.message}"
    return fitted


def _terms_speed(p: Problem, terms: list) -> float:
    for c, v in terms:
        if "speed_m_per_s" in v:
            return float(v["speed_m_per_s"])
    return float(p.base["train"]["speed_m_per_s"])


def _with_speed(p: Problem, terms: list, term) -> list:
    """``terms`` + ``term`` + the constant speed at its current value, unless a term already
    carries the speed: the starting point of a joint fit with the speed free."""
    out = terms + [term]
    if any(c.kind in ("speed", "speed_change") for c, _ in terms):
        return out
    return out + [(_speed_candidate(p), {"speed_m_per_s": _terms_speed(p, terms)})]


def _flat(p, terms, cand, best, count, t0, max_sims, run_terms, window_m=0.4):
    """Wheel flat (depth) or wheel impact (force): its impacts recur every wheel revolution
    2πR, so the response to a flat of phase φ is (away from the first impact) the response to
    phase 0 delayed by φ/v.  The phase is found by cross-correlating the residual with that
    delayed response over one revolution (band-limited delay by FFT, one simulation at the
    amplitude parameter's start value); amplitude, phase (within ± ``window_m``) and the
    speed are then fitted jointly by least squares, the amplitude in log10 from the projected
    one."""
    base = run_terms(terms)
    circ = float(cand.params[0].hi)
    v = _terms_speed(p, terms)
    amp = cand.params[1]
    d0 = amp.value(amp.x0)
    e1 = run_terms(terms + [(cand, {"phase_m": 0.0, amp.name: d0})])
    w = p.fit.weights()[:, None]
    d = (e1.m - base.m) * w
    r = base.r
    n = d.shape[1]
    nfft = 2 * n
    D = np.fft.rfft(d, nfft, axis=1)
    f = np.fft.rfftfreq(nfft, 1.0 / p.fit.fs_hz)
    shifts = np.arange(0.0, circ / v, 0.125 / p.fit.fs_hz)
    rss0 = float(np.sum(r**2))
    scores = []
    for s_ in shifts:
        ds = np.fft.irfft(D * np.exp(-2j * np.pi * f * s_), nfft, axis=1)[:, :n]
        c = float(np.sum(ds * r))
        e = float(np.sum(ds * ds))
        scores.append((rss0 - c * c / e if c > 0 else rss0, c / max(e, 1e-300)))
    i = int(np.argmin([sc_[0] for sc_ in scores]))
    phase = float(shifts[i] * v)
    alpha = float(np.clip(scores[i][1], 0.05, 5.0))
    lo_d, hi_d = amp.lo, amp.hi
    x_d = float(np.clip(np.log10(d0 * alpha), lo_d, hi_d))
    local = replace(cand, params=(Param("phase_m", phase - window_m, phase + window_m, phase), Param(amp.name, lo_d, hi_d, x_d, log=True)))
    start = {"phase_m": phase, amp.name: 10.0**x_d}
    best["rss"] = np.inf  # the unit-phase probe is not a hypothesis
    best["start"] = _with_speed(p, terms, (local, start))
    run_terms(best["start"])
    # each run resolves the flat's impact (model.cheap: about 15× the steps of the others)
    return _refit(p, best, count, t0, min(max_sims, FLAT_MAX_SIMS), run_terms)


def ridge_gcv(D: np.ndarray, r: np.ndarray, n_alpha: int = 80, n_eff: float | None = None) -> tuple[np.ndarray, float, float]:
    """Tikhonov-regularised least squares min ‖r − D·c‖² + α‖c‖², α by generalised
    cross-validation V(α) = RSS/(1 − tr(H)/n)² (Golub, Heath & Wahba 1979, Technometrics
    21(2):215-223), through the SVD of D.  ``n_eff`` replaces the row count n when the rows
    are correlated (a band-limited residual: n/τ_int), which GCV with white rows would
    under-regularise.  Returns (c, α, effective number of parameters tr(H))."""
    U, sv, Vt = np.linalg.svd(D, full_matrices=False)
    beta = U.T @ r
    n = float(n_eff) if n_eff else float(len(r))
    rss_perp = float(r @ r - beta @ beta)
    top = float(sv[0] ** 2) if len(sv) else 1.0
    best = None
    for a in top * np.logspace(-10, 1, n_alpha):
        f = sv**2 / (sv**2 + a)
        rss = float(np.sum(((1 - f) * beta) ** 2)) + rss_perp
        dof = float(np.sum(f))
        g = rss / max(1.0 - dof / n, 1e-3) ** 2
        if best is None or g < best[0]:
            best = (g, a, f, dof)
    _, a, f, dof = best
    c = Vt.T @ (f / np.where(sv > 0, sv, 1.0) * beta)
    return c, float(a), dof


def _profile(p, terms, cand, best, count, t0, run_terms):
    """Track irregularity of unknown shape: a Fourier series over the span (wavelengths
    :func:`~trainbridge.diagnosis.candidates.profile_wavelengths_m`).  The bridge response is
    (nearly) linear in a small irregularity, so one run per unit sine and cosine term gives
    the sensitivity D of the residual to the coefficients; they are fitted to the residual by
    Tikhonov-regularised least squares (α by GCV: :func:`ridge_gcv`), the profile so found is
    run as it is, and the speed is then refitted with the profile held."""
    base = run_terms(terms)
    w = p.fit.weights()[:, None]
    lams = profile_wavelengths_m(p.ctx.length_m)
    cols = []
    # each unit run with its clock refitted, as every hypothesis's is (holding the baseline's
    # clock instead gave a profile of D1-band rms +58 % and correlation 0.38 with the truth's,
    # against +20 % and 0.64; in the harmonic projection a wrong wavelength, cut 2.0x not 13.8x)
    for lam in lams:
        for phase in (0.0, np.pi / 2):
            e = run_terms(terms + [(cand, {"harmonics": [[float(lam), PROFILE_UNIT_M, phase]]})])
            cols.append(((e.m - base.m) * w * base.gains[:, None]).ravel())
    D = np.vstack(cols).T
    # a wave the sensors barely see (the car bodies ride it quasi-statically, or the train's
    # axle pattern cancels it) is left out: least squares would give it any amplitude
    norms = np.linalg.norm(D, axis=0).reshape(-1, 2).max(axis=1)
    seen = norms >= PROFILE_MIN_OBSERVABILITY * norms.max()
    Ds, r = D[:, np.repeat(seen, 2)], base.r.ravel()
    _, alpha_gcv, _ = ridge_gcv(Ds, r, n_eff=effective_sample_size(base.r))
    sv1 = float(np.linalg.norm(Ds, 2)) ** 2
    alphas = np.geomspace(alpha_gcv, max(alpha_gcv, PROFILE_PATH_MAX_ALPHA * sv1), PROFILE_PATH_POINTS + 1)
    best["rss"] = np.inf  # the unit-term probes are not hypotheses
    runs = []
    for alpha in alphas:   # run the path: the fit is linear, the passage is not (module constants)
        c_seen, dof = ridge_solution(Ds, r, alpha)
        c = np.zeros(D.shape[1])
        c[np.repeat(seen, 2)] = c_seen
        cs, cc = c[0::2], c[1::2]
        amp = np.minimum(PROFILE_UNIT_M * np.hypot(cs, cc), IRREGULARITY_MAX_AMPLITUDE_M)
        phase = np.arctan2(cc, cs)
        values = {"harmonics": [[float(lam), float(a), float(ph)] for lam, a, ph, k in zip(lams, amp, phase, seen) if k],
                  "unobserved_wavelengths_m": [float(lam) for lam, k in zip(lams, seen) if not k],
                  "gcv_alpha": float(alpha_gcv), "alpha": float(alpha), "effective_parameters": dof}
        start = _with_speed(p, terms, (cand, values))
        runs.append((run_terms(start).rss, start, dof))
        if alpha_gcv >= PROFILE_PATH_MAX_ALPHA * sv1:
            break
    _, best["start"], dof = min(runs, key=lambda e: e[0])
    fitted = _refit(p, best, count, t0, count[0] + PROFILE_SPEED_SIMS, run_terms)
    fitted.message = (f"{int(seen.sum())} of {len(lams)} harmonics ({lams[-1]:.1f}-{lams[0]:.1f} m; the others not seen "
                      f"by the sensors) by regularised least squares ({dof:.1f} effective parameters, the best run of "
                      f"{len(runs)} on the path from GCV's α), then the speed: {fitted.message}")
    return fitted


def ridge_solution(D: np.ndarray, r: np.ndarray, alpha: float) -> tuple[np.ndarray, float]:
    """Tikhonov solution c = argmin ‖r − D·c‖² + α‖c‖² and its effective number of
    parameters tr(H) [-] (Golub, Heath & Wahba 1979)."""
    U, sv, Vt = np.linalg.svd(D, full_matrices=False)
    f = sv**2 / (sv**2 + alpha)
    return Vt.T @ (f / np.where(sv > 0, sv, 1.0) * (U.T @ r)), float(np.sum(f))

"""An independent reference simulator of planar trains on a simply supported beam bridge.

Written for the diagnosis bench (issue 16, item 3) so that the diagnosis can be tried on
recordings that trainbridge's own code did not make.  It imports **nothing from trainbridge**
(only numpy, scipy and the standard library; the car data are read from a vehicle preset
file, which is data) and it differs from trainbridge's nominal model in form, the way a
field model does:

==========================  ==============================  ===============================
part                        trainbridge nominal              this simulator
==========================  ==============================  ===============================
bridge                      modal: 10 modes of 20 beam       all DOFs of 48 Hermite beam
                            elements                         elements, consistent mass
damping                     modal ratio                      Rayleigh α·M + β·K in physical
                                                             coordinates
time integration            generalized-α (Exudyn), 2 ms     Newmark average acceleration,
                                                             0.5 ms, active-set iteration
wheel-rail contact          Hertz, rigid rail on the deck    Hertz linearised at the static
                                                             wheel load, in series with the
                                                             track under the wheel (rail on
                                                             pads and ballast as a Winkler
                                                             beam: k = 8·EI·β³, damping),
                                                             loss of contact
load on the deck            at the wheel                     at the wheel, or (case
                                                             ``ballast_load_spreading``)
                                                             spread by the Winkler beam's
                                                             foundation pressure
vehicle                     catalogue preset                 preset × :data:`AS_BUILT`
sensors                     at their nominal positions       ±0.1 m placement error
recording chain             —                                3rd-order Butterworth at 50 Hz,
                                                             250 Hz sampling, white noise
==========================  ==============================  ===============================

Sources of the formulas: Euler–Bernoulli Hermite beam element stiffness and consistent mass
(Przemieniecki 1968, *Theory of Matrix Structural Analysis*, ch. 5 and 11); Newmark's average
acceleration method (Newmark 1959, J. Eng. Mech. Div. ASCE 85(3)); Hertz wheel-rail constant
G = 3.86·R^−0.115·1e−8 m/N^(2/3) (Zhai 1996, *Vehicle System Dynamics* 25); rail on an
elastic foundation, deflection and foundation pressure ``(β/2)·e^(−β|ξ|)(cos βξ + sin βξ)``
(Hetényi 1946, *Beams on Elastic Foundation*); Rayleigh damping fitted at two frequencies
(Chopra, *Dynamics of Structures*, §11.4); German "low disturbance" track spectrum
``S(Ω) = A·Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))`` (Claus & Schiehlen 1998, *Vehicle System
Dynamics* 29).

    python bench/independent_planar_fe.py            # the healthy case, its peaks and CPU time
"""
from __future__ import annotations

import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg as sla
from scipy import signal as sps

ROOT = Path(__file__).resolve().parents[1]
PRESET = ROOT / "trainbridge" / "data" / "vehicles" / "brazil_emu_car.toml"
GRAVITY = 9.81

#: the as-built cars against their data sheet (factor per preset value): passengers on board,
#: worn primary springs, dampers off their nominal rating — not the generator's set
AS_BUILT = {("car_body", "mass_kg"): 1.035, ("car_body", "Iyy_kg_m2"): 1.02, ("bogie", "mass_kg"): 0.985,
            ("wheelset", "mass_kg"): 1.01, ("primary", "kz_N_per_m"): 0.92, ("primary", "cz_N_s_per_m"): 0.9,
            ("secondary", "kz_N_per_m"): 1.06, ("secondary", "cz_N_s_per_m"): 1.1}


@dataclass
class Bridge:
    """The seed-002 30 m span as the drawings give it (units SI)."""

    span_m: float = 30.0
    youngs_modulus_Pa: float = 29.43e9
    second_moment_m4: float = 0.93
    mass_per_length_kg_per_m: float = 9020.0
    end_zone_m: float = 3.0                 # thickened girder ends
    end_second_moment_m4: float = 1.49
    end_mass_per_length_kg_per_m: float = 11386.0
    damping_ratio: float = 0.025            # Rayleigh, at the first two frequencies
    n_elements: int = 48
    # concealed effects (None / 0 = absent)
    stiffness_loss: tuple | None = None     # (x_start_m, x_end_m, fraction)
    added_mass_kg_per_m: float = 0.0
    bearing_stiffness_N_per_m: float | None = None       # each bearing line; None = rigid
    rotational_restraint_N_m_per_rad: float = 0.0        # each end


@dataclass
class Track:
    """Rail (2 × UIC 60) on pads and ballast over sleepers at 0.6 m, as a Winkler beam (SI)."""

    rail_EI_N_m2: float = 2 * 2.1e11 * 3.055e-5
    pad_N_per_m: float = 2 * 291.7e6      # per sleeper, both rails
    ballast_N_per_m: float = 48.0e6       # per sleeper
    ballast_N_s_per_m: float = 144.0e3    # per sleeper
    sleeper_spacing_m: float = 0.6
    spread_loads: bool = False            # the deck sees the foundation pressure, not a point load
    rigid: bool = False                   # no track: the wheel on the deck (the nominal's form)

    @property
    def beta_per_m(self) -> float:
        k_f = 1.0 / (1.0 / self.pad_N_per_m + 1.0 / self.ballast_N_per_m) / self.sleeper_spacing_m
        return (k_f / (4.0 * self.rail_EI_N_m2)) ** 0.25

    @property
    def point_stiffness_N_per_m(self) -> float:
        return 8.0 * self.rail_EI_N_m2 * self.beta_per_m ** 3

    @property
    def point_damping_N_s_per_m(self) -> float:
        return self.ballast_N_s_per_m / self.sleeper_spacing_m * 2.0 / self.beta_per_m


@dataclass
class Train:
    n_cars: int = 4
    speed_m_per_s: float = 33.33
    lead_in_m: float = 15.0               # car front before the bridge at t = 0
    acceleration_m_per_s2: float = 0.0    # from t = 0 (speed_change)
    irregularity: object = None           # callable x_m -> rail top elevation [m], or None


@dataclass
class Sensor:
    name: str
    quantity: str      # displacement | strain | acceleration
    x_m: float
    fibre_z_m: float = 0.0


def car_data(factors: dict | None = None) -> dict:
    p = tomllib.loads(PRESET.read_text())
    for (sec, key), f in (AS_BUILT if factors is None else factors).items():
        p[sec][key] *= f
    g = p["geometry"]
    return {"m_b": p["car_body"]["mass_kg"], "J_b": p["car_body"]["Iyy_kg_m2"], "m_t": p["bogie"]["mass_kg"],
            "J_t": p["bogie"]["Iyy_kg_m2"], "m_w": p["wheelset"]["mass_kg"],
            "k1": 2 * p["primary"]["kz_N_per_m"], "c1": 2 * p["primary"]["cz_N_s_per_m"],
            "k2": 2 * p["secondary"]["kz_N_per_m"], "c2": 2 * p["secondary"]["cz_N_s_per_m"],
            "a": g["bogie_half_spacing_m"], "b": g["axle_half_spacing_m"], "L": g["length_m"], "R": g["wheel_radius_m"]}


def car_mck(d: dict):
    """Mass, damping, stiffness of one car; DOFs [y_b, θ_b, y_f, θ_f, y_r, θ_r, w1..w4] (up,
    front rising positive) and the axle distances behind the car front [m]."""
    n = 10
    M = np.diag([d["m_b"], d["J_b"], d["m_t"], d["J_t"], d["m_t"], d["J_t"]] + [d["m_w"]] * 4)
    K, C = np.zeros((n, n)), np.zeros((n, n))
    for i, s in ((0, 1.0), (1, -1.0)):
        g = np.zeros(n)
        g[0], g[1], g[2 + 2 * i] = 1.0, s * d["a"], -1.0
        K += d["k2"] * np.outer(g, g)
        C += d["c2"] * np.outer(g, g)
        for j, sj in ((0, 1.0), (1, -1.0)):
            g = np.zeros(n)
            g[2 + 2 * i], g[3 + 2 * i], g[6 + 2 * i + j] = 1.0, sj * d["b"], -1.0
            K += d["k1"] * np.outer(g, g)
            C += d["c1"] * np.outer(g, g)
    c = 0.5 * d["L"]
    offsets = np.array([c - d["a"] - d["b"], c - d["a"] + d["b"], c + d["a"] - d["b"], c + d["a"] + d["b"]])
    return M, C, K, offsets


def hermite(xi, le: float, order: int = 0):
    """Cubic Hermite shape functions of a beam element (ξ ∈ [0, 1], array): N (order 0), dN/dx
    (1) or d²N/dx² (2); shape (4, len(ξ))."""
    xi = np.asarray(xi, float)
    if order == 0:
        return np.array([1 - 3 * xi**2 + 2 * xi**3, le * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3, le * (-xi**2 + xi**3)])
    if order == 1:
        return np.array([-6 * xi + 6 * xi**2, le * (1 - 4 * xi + 3 * xi**2), 6 * xi - 6 * xi**2, le * (-2 * xi + 3 * xi**2)]) / le
    return np.array([-6 + 12 * xi, le * (-4 + 6 * xi), 6 - 12 * xi, le * (-2 + 6 * xi)]) / le**2


class BeamFE:
    """Hermite beam elements, DOFs (w, θ) per node; pinned ends unless bearings are elastic."""

    def __init__(self, br: Bridge):
        self.br = br
        ne = br.n_elements
        self.le = br.span_m / ne
        nd = 2 * (ne + 1)
        K, M = np.zeros((nd, nd)), np.zeros((nd, nd))
        for e in range(ne):
            xc = (e + 0.5) * self.le
            end = xc < br.end_zone_m or xc > br.span_m - br.end_zone_m
            EI = br.youngs_modulus_Pa * (br.end_second_moment_m4 if end else br.second_moment_m4)
            m = (br.end_mass_per_length_kg_per_m if end else br.mass_per_length_kg_per_m) + br.added_mass_kg_per_m
            if br.stiffness_loss is not None:
                x0, x1, f = br.stiffness_loss   # the overlap of the element with the damaged zone
                ov = max(0.0, min(x1, xc + self.le / 2) - max(x0, xc - self.le / 2)) / self.le
                EI *= 1.0 - f * ov
            l = self.le
            ke = EI / l**3 * np.array([[12, 6 * l, -12, 6 * l], [6 * l, 4 * l * l, -6 * l, 2 * l * l],
                                       [-12, -6 * l, 12, -6 * l], [6 * l, 2 * l * l, -6 * l, 4 * l * l]])
            me = m * l / 420 * np.array([[156, 22 * l, 54, -13 * l], [22 * l, 4 * l * l, 13 * l, -3 * l * l],
                                         [54, 13 * l, 156, -22 * l], [-13 * l, -3 * l * l, -22 * l, 4 * l * l]])
            ix = slice(2 * e, 2 * e + 4)
            K[ix, ix] += ke
            M[ix, ix] += me
        for node in (0, ne):
            K[2 * node + 1, 2 * node + 1] += br.rotational_restraint_N_m_per_rad
            if br.bearing_stiffness_N_per_m is not None:
                K[2 * node, 2 * node] += br.bearing_stiffness_N_per_m
        keep = np.arange(nd)
        if br.bearing_stiffness_N_per_m is None:
            keep = np.setdiff1d(keep, [0, 2 * ne])
        self.keep = keep
        self.K, self.M = K[np.ix_(keep, keep)], M[np.ix_(keep, keep)]
        w2, _ = sla.eigh(self.K, self.M)
        self.freqs_hz = np.sqrt(np.abs(w2)) / (2 * np.pi)
        o1, o2 = np.sqrt(w2[:2])
        z = br.damping_ratio
        alpha, beta = 2 * z * o1 * o2 / (o1 + o2), 2 * z / (o1 + o2)
        self.C = alpha * self.M + beta * self.K
        self._col = -np.ones(nd, int)
        self._col[keep] = np.arange(len(keep))

    def rows(self, x, order: int = 0) -> np.ndarray:
        """Interpolation rows over the kept DOFs, one per position x [m]: w(x), w'(x) or
        w''(x) (``order`` 0, 1, 2); zero off the deck."""
        x = np.atleast_1d(np.asarray(x, float))
        r = np.zeros((len(x), len(self.keep) + 1))     # the last column collects removed DOFs
        on = (x >= 0.0) & (x <= self.br.span_m)
        e = np.clip((x[on] / self.le).astype(int), 0, self.br.n_elements - 1)
        N = hermite(x[on] / self.le - e, self.le, order)
        idx = np.flatnonzero(on)
        for k in range(4):
            np.add.at(r, (idx, self._col[2 * e + k]), N[k])
        return r[:, :-1]

    def row(self, x: float, order: int = 0) -> np.ndarray:
        return self.rows([x], order)[0]


def german_low_disturbance(seed: int, x_min_m: float = -60.0, x_max_m: float = 300.0,
                           wavelength_min_m: float = 2.0, wavelength_max_m: float = 50.0):
    """A vertical rail profile [m] sampled from the German low-disturbance spectrum (Claus &
    Schiehlen 1998: A_v = 4.032e-7 m·rad, Ω_c = 0.8246 rad/m, Ω_r = 0.0206 rad/m), as a sum of
    cosines with random phases (seeded); returns a callable x -> z."""
    A, Oc, Or = 4.032e-7, 0.8246, 0.0206
    rng = np.random.default_rng(seed)
    Om = np.linspace(2 * np.pi / wavelength_max_m, 2 * np.pi / wavelength_min_m, 400)
    dO = Om[1] - Om[0]
    S = A * Oc**2 / ((Om**2 + Or**2) * (Om**2 + Oc**2))      # one-sided, m²/(rad/m)
    amp = np.sqrt(2 * S * dO)
    ph = rng.uniform(0, 2 * np.pi, len(Om))
    xs = np.arange(x_min_m, x_max_m, 0.05)
    z = (amp[:, None] * np.cos(Om[:, None] * xs[None, :] + ph[:, None])).sum(axis=0)
    return lambda x: np.interp(x, xs, z)


def winkler_kernel(beta_per_m: float, n: int = 61):
    """Stations ξ [m] over ±3π/β and weights (summing to 1) of the foundation pressure of a
    rail on an elastic foundation under a unit point load, p(ξ) = (β/2)·e^(−β|ξ|)(cos βξ +
    sin β|ξ|) (Hetényi 1946, ch. 2): how the track spreads a wheel load over what carries it."""
    xi = np.linspace(-3 * np.pi / beta_per_m, 3 * np.pi / beta_per_m, n)
    wk = beta_per_m / 2 * np.exp(-beta_per_m * np.abs(xi)) * (np.cos(beta_per_m * xi) + np.sin(beta_per_m * np.abs(xi)))
    wk = wk * (xi[1] - xi[0])
    return xi, wk / wk.sum()


@dataclass
class Result:
    time_s: np.ndarray
    sensors: dict
    wheel_loads_N: np.ndarray
    freqs_hz: np.ndarray
    info: dict = field(default_factory=dict)


def simulate(br: Bridge, tr: Train, sensors: list[Sensor], track: Track | None = None, dt_s: float = 5e-4,
             tail_s: float = 3.0, car_factors: dict | None = None) -> Result:
    """Simulate the passage; sensor histories at every step."""
    track = track or Track()
    fe = BeamFE(br)
    d = car_data(car_factors)
    Mc, Cc, Kc, offsets = car_mck(d)
    nb, nv = len(fe.keep), 10 * tr.n_cars
    n = nb + nv
    M, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    M[:nb, :nb], C[:nb, :nb], K[:nb, :nb] = fe.M, fe.C, fe.K
    F = np.zeros(n)
    for i in range(tr.n_cars):
        s = slice(nb + 10 * i, nb + 10 * i + 10)
        M[s, s], C[s, s], K[s, s] = Mc, Cc, Kc
        F[s] = -GRAVITY * np.array([d["m_b"], 0, d["m_t"], 0, d["m_t"], 0] + [d["m_w"]] * 4)
    wheel_dof = np.array([nb + 10 * i + 6 + j for i in range(tr.n_cars) for j in range(4)])
    axle_off = np.array([i * d["L"] + o for i in range(tr.n_cars) for o in offsets])
    P_static = (0.5 * d["m_b"] + d["m_t"]) * GRAVITY / 2 + d["m_w"] * GRAVITY
    Gh = 3.86 * d["R"] ** -0.115 * 1e-8
    k_wheel = 1.5 * (P_static / 2) ** (1 / 3) / Gh          # one wheel, linearised at half the axle load
    k_c = 2 * k_wheel                                         # the wheelset
    k_t, c_t = track.point_stiffness_N_per_m, track.point_damping_N_s_per_m
    k_s = k_c if track.rigid else 1.0 / (1.0 / k_c + 1.0 / k_t)   # contact in series with the track
    c_s = 0.0 if track.rigid else c_t * (k_s / k_t) ** 2           # the track damper seen through the series spring
    beta = track.beta_per_m
    xi, wk = winkler_kernel(beta)

    def deck_rows(x, order=0):
        if not track.spread_loads:
            return fe.rows(x, order)
        R = fe.rows((x[:, None] + xi[None, :]).ravel(), order).reshape(len(x), len(xi), nb)
        return np.einsum("j,kjn->kn", wk, R)

    def pos(t):
        return -tr.lead_in_m + tr.speed_m_per_s * t + 0.5 * tr.acceleration_m_per_s2 * t * t

    irr = tr.irregularity or (lambda x: 0.0 * np.asarray(x))
    t_end = (tr.lead_in_m + tr.n_cars * d["L"] + br.span_m) / tr.speed_m_per_s + tail_s
    if tr.acceleration_m_per_s2:
        dist = tr.lead_in_m + tr.n_cars * d["L"] + br.span_m
        a, v = tr.acceleration_m_per_s2, tr.speed_m_per_s
        t_end = (-v + np.sqrt(v * v + 2 * a * dist)) / a + tail_s
    nt = int(round(t_end / dt_s)) + 1

    nw = len(axle_off)

    def contact_terms(t):
        """Rows L (δ = L·u + r), the convective rows V·∂L/∂x (δ̇ = L·u̇ + Ld·u + ṙ), r."""
        x = pos(t) - axle_off
        rows, drows = np.zeros((nw, n)), np.zeros((nw, n))
        rows[:, :nb] = deck_rows(x)
        drows[:, :nb] = (tr.speed_m_per_s + tr.acceleration_m_per_s2 * t) * deck_rows(x, 1)
        rows[np.arange(nw), wheel_dof] = -1.0
        return rows, drows, np.asarray(irr(x), float)

    # static state with the train on the approach (the bridge unloaded): every wheel in contact
    L0, _, r0 = contact_terms(0.0)
    Ks = K + k_s * L0.T @ L0
    u = np.linalg.solve(Ks, F - k_s * L0.T @ r0)
    v, a = np.zeros(n), np.zeros(n)
    b1, b2 = 1.0 / (0.25 * dt_s**2), 0.5 / (0.25 * dt_s)     # Newmark β = 1/4, γ = 1/2
    sens_rows = [(s, fe.row(s.x_m, 2 if s.quantity == "strain" else 0)) for s in sensors]
    out = {s.name: np.zeros(nt) for s in sensors}
    P = np.zeros((nt, len(axle_off)))
    r_prev = r0
    A0 = K + b1 * M + b2 * C     # the constant part of the Newmark iteration matrix
    active = np.ones(len(axle_off), bool)
    for it in range(nt):
        t = it * dt_s
        if it > 0:
            rows, drows, r = contact_terms(t)
            rdot = (r - r_prev) / dt_s
            # Newmark: a_{n+1} = b1·u_{n+1} − au, v_{n+1} = b2·u_{n+1} − vu
            au = b1 * u + b1 * dt_s * v + (1.0 / (2 * 0.25) - 1.0) * a
            vu = b2 * u + (0.5 / 0.25 - 1.0) * v + dt_s * (0.5 / (2 * 0.25) - 1.0) * a
            rhs0 = F + M @ au + C @ vu
            for _ in range(8):
                La, Ld = rows[active], drows[active]
                A = A0 + La.T @ ((k_s + b2 * c_s) * La + c_s * Ld)
                rhs = rhs0 - La.T @ (k_s * r[active] + c_s * (rdot[active] - La @ vu))
                un = np.linalg.solve(A, rhs)
                vn = b2 * un - vu
                force = k_s * (rows @ un + r) + c_s * (rows @ vn + drows @ un + rdot)
                new = force > 0.0
                if np.array_equal(new, active):
                    break
                active = new
            an = b1 * un - au
            u, v, a = un, vn, an
            r_prev = r
        else:
            delta = L0 @ u + r0
            force = k_s * delta
        P[it] = np.where(active, force, 0.0)
        for s, row in sens_rows:
            if s.quantity == "displacement":
                out[s.name][it] = row @ u[:nb]
            elif s.quantity == "acceleration":
                out[s.name][it] = row @ a[:nb]
            else:
                out[s.name][it] = -s.fibre_z_m * (row @ u[:nb])
    # measured from the bridge's state before the train: the live-load response
    for s, _ in sens_rows:
        if s.quantity != "acceleration":
            out[s.name] -= out[s.name][0]
    return Result(np.arange(nt) * dt_s, out, P, fe.freqs_hz,
                  {"k_contact_N_per_m": k_c, "k_track_N_per_m": k_t, "c_track_N_s_per_m": c_t, "beta_per_m": beta,
                   "static_wheelset_load_N": P_static, "dt_s": dt_s})


def record(res: Result, seed: int, fs_hz: float = 250.0, filter_hz: float = 50.0, noise=(0.01, 0.03),
           quantities: dict | None = None, drift: dict | None = None):
    """The recording chain: causal 3rd-order Butterworth, sampling, a sensor's drift
    (``{name: (offset, rate_per_s)}``), white noise (fraction of each channel's peak; static
    channels, accelerations).  Returns (recording, clean) as dicts of arrays."""
    fs_sim = 1.0 / (res.time_s[1] - res.time_s[0])
    sos = sps.butter(3, filter_hz, btype="low", fs=fs_sim, output="sos")
    step = int(round(fs_sim / fs_hz))
    t = res.time_s[::step]
    rng = np.random.default_rng(seed)
    rec, clean = {"time_s": t}, {"time_s": t}
    for name, y in res.sensors.items():
        x = sps.sosfilt(sos, y)[::step]
        if drift and name in drift:
            off, rate = drift[name]
            x = x + off + rate * t
        frac = noise[1] if (quantities or {}).get(name) == "acceleration" else noise[0]
        clean[name] = x
        rec[name] = x + rng.normal(0.0, frac * float(np.max(np.abs(x))), len(x))
    return rec, clean


def default_sensors(rng=None) -> list[Sensor]:
    """The seven gauges of the diagnosis bench, each placed within ±0.1 m of its nominal spot."""
    dx = (lambda: 0.0) if rng is None else (lambda: float(rng.uniform(-0.1, 0.1)))
    return [Sensor("w_q1_m", "displacement", 7.5 + dx()), Sensor("w_mid_m", "displacement", 15.0 + dx()),
            Sensor("w_q3_m", "displacement", 22.5 + dx()),
            Sensor("eps_q1_bottom", "strain", 7.5 + dx(), -1.2), Sensor("eps_mid_bottom", "strain", 15.0 + dx(), -1.2),
            Sensor("eps_q3_bottom", "strain", 22.5 + dx(), -1.2), Sensor("a_mid_m_per_s2", "acceleration", 15.0 + dx())]


if __name__ == "__main__":
    t0 = time.process_time()
    res = simulate(Bridge(), Train(), default_sensors())
    print(f"f1..f3 = {res.freqs_hz[:3].round(3)} Hz; steps {len(res.time_s)}; CPU {time.process_time() - t0:.1f} s")
    for k, y in res.sensors.items():
        print(f"{k:16s} min {y.min(): .4e} max {y.max(): .4e}")
    print(res.info)

"""Concealed-effect test cases: a nominal scenario and a "field recording" of a truth that
differs from it in one or two concealed effects *and* in model form.

The truth is never the nominal plus the effect alone (issue 4, "make the cases honest"):

* finer model: 60 elements instead of 20, 30 modes instead of 10, dt = 1 ms instead of 2 ms;
* different vehicle detail: 10-DOF planar cars (truth) against one sprung mass per axle
  (nominal), with the same static axle loads (``vehicle="sprung"``); or planar cars in both,
  the truth's built from data that differ from the catalogue preset the nominal uses, as a
  real car differs from its data sheet (``vehicle="planar"``, :data:`TRUE_CAR_CHANGES`); or
  moving forces in both (``vehicle="moving_force"``, the fast cases of the default test suite);
* a clock offset (the recording starts 0.3 s earlier than the nominal lead-in says) and a
  1.5 % speed error;
* the track: rigid, except in the wheel-flat case, where nominal and truth both carry the
  compliant track of :data:`TRACK_UNDER_WHEEL` (:data:`CONTEXT`);
* a causal 4th-order Butterworth anti-alias filter at 40 Hz (with its phase lag), sampling at
  200 Hz, and white noise of 1 % (displacement, strain) or 3 % (acceleration) of each
  channel's peak, seeded.

Bridge: the seed-002 30 m prestressed concrete span (``examples/seed002_30m_8car.toml``)
under 3 cars of the ``brazil_emu_car`` preset (3 cars instead of 8 keep a diagnosis to about
a minute).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import signal as sps

from ..scenario import Scenario, load_scenario
from ..train import flat_resolving_step_s

L_M = 30.0
#: each case: concealed effects as (kind, params) and the parameter to recover per kind
CASES: dict[str, list[tuple[str, dict]]] = {
    "none": [],
    "stiffness_loss": [("stiffness_loss", {"x_start_m": 5.0, "x_end_m": 12.0, "fraction": 0.40})],
    "elastic_bearings": [("elastic_bearings", {"stiffness_N_per_m": 4.0e8})],
    "rotational_restraint": [("rotational_restraint", {"stiffness_N_m_per_rad": 2.0e9})],
    "added_mass": [("added_mass", {"mass_per_length_kg_per_m": 2500.0})],
    "damping": [("damping", {"ratio": 0.06, "kind": "rayleigh", "modes": [1, 2]})],
    "speed_change": [("speed_change", {"acceleration_m_per_s2": -0.6})],
    "sensor_gain": [("sensor_gain", {"sensor": "eps_q1_bottom", "gain": 1.2})],
    "sensor_offset": [("sensor_offset", {"sensor": "w_mid_m", "offset": -2.0e-4})],
    # a strain gauge warming during the recording: 1 µε at the start and 0.4 µε/s (3.2 µε,
    # 4.5 % of the channel's range, over the 8 s recording)
    "sensor_drift": [("sensor_drift", {"sensor": "eps_mid_bottom", "offset": 1.0e-6, "rate_per_s": 4.0e-7})],
    "ballast_load_spreading": [("ballast_load_spreading", {"length_m": 3.0})],
    # the rail bends over 4 m from each deck end to the approach (a rail on ballast: a few
    # times 1/beta, beta ~ 1 1/m) where the nominal lets it kink at the joints
    "track_transition": [("track_transition", {"length_m": 4.0})],
    "track_irregularity": [("track_irregularity", {"source": "harmonic", "amplitude_m": 1.5e-3, "wavelength_m": 7.0})],
    # real track is never one harmonic: a random profile from the FRA class 6 spectrum (the best
    # class), wavelengths 2-50 m, sample seed fixed here before any diagnosis was run on it
    "random_irregularity": [("track_irregularity", {"source": "fra", "fra_class": 6, "seed": 7,
                                                    "wavelength_min_m": 2.0, "wavelength_max_m": 50.0})],
    "wheel_flat": [("wheel_flat", {"car": 1, "wheelset": 1, "depth_m": 1.0e-3, "wheel_radius_m": 0.4575})],
    "vehicle_bridge_interaction": [("vehicle_bridge_interaction", {"enabled": True})],
    # an impact on the leading wheelset once per revolution: 120 kN over 3 ms, 2.2 x the 55 kN
    # static axle load (an impulse of 180 N·s; the candidate assumes 2 ms, so it must find
    # 180 kN), resolved in the truth.  At 40 kN it stays unnamed (docs/diagnosis.md)
    "wheel_impact": [("wheel_impact", {"car": 1, "wheelset": 1, "force_N": 1.2e5, "duration_s": 0.003,
                                       "wheel_radius_m": 0.4575, "phase_m": 1.1})],
    "added_mass+sensor_gain": [("added_mass", {"mass_per_length_kg_per_m": 2500.0}),
                               ("sensor_gain", {"sensor": "eps_q1_bottom", "gain": 1.2})],
}

#: the track both nominal and truth carry in a case (a known part of the line, not concealed):
#: a wheel flat's impact is governed by the track under the wheel.  On rigid track a 1 mm
#: flat at 80 km/h hops and strikes at up to 34x the static load, and its bridge response is
#: chaotic in the flat's phase (24 mm of phase changed it 10x); on this compliant track the
#: same change alters it by 22-27 %, what a 1 ms shift of the impacts does to a 40 Hz band.
#: Values: the seed-002 ballasted track (pad 291.7 MN/m, ballast 48 MN/m per sleeper at 0.6 m,
#: rails 2 x 60 kg/m) as a Winkler beam, k = 2k_f/beta = 1.3e8 N/m; damping and mass of the
#: order of a sleeper bay (the P2-model values of Jenkins et al. 1974 are of this order)
TRACK_UNDER_WHEEL = {"mass_kg": 400.0, "stiffness_N_per_m": 1.3e8, "damping_N_s_per_m": 2.0e5}
CONTEXT: dict[str, list[tuple[str, dict]]] = {"wheel_flat": [("track_compliance", TRACK_UNDER_WHEEL)]}

#: how the truth's cars differ from the ``brazil_emu_car`` preset of the nominal in the
#: ``vehicle="planar"`` cases (factor per preset value): within the scatter of a fleet's
#: masses and of suspension elements against their data sheets.  Three times these (body
#: +6 %, primary stiffness −12 %, …) left a misfit above the noise of 0.0116 (NRMSE) in the
#: control, as large as the vehicle-excited effects themselves (VBI: 0.0195)
TRUE_CAR_CHANGES = {("car_body", "mass_kg"): 1.02, ("car_body", "Iyy_kg_m2"): 1.03, ("bogie", "mass_kg"): 1.02,
                    ("wheelset", "mass_kg"): 0.99, ("primary", "kz_N_per_m"): 0.95, ("primary", "cz_N_s_per_m"): 1.08,
                    ("secondary", "kz_N_per_m"): 1.04, ("secondary", "cz_N_s_per_m"): 0.94}

#: which calibrated parameter is compared with the truth, per effect kind
RECOVER = {"stiffness_loss": "fraction", "elastic_bearings": "stiffness_N_per_m",
           "rotational_restraint": "stiffness_N_m_per_rad", "added_mass": "mass_per_length_kg_per_m",
           "damping": "ratio", "speed_change": "acceleration_m_per_s2", "sensor_gain": "gain",
           "sensor_offset": "offset", "sensor_drift": "rate_per_s", "ballast_load_spreading": "length_m", "track_transition": "length_m",
           "track_irregularity": "amplitude_m", "wheel_flat": "depth_m", "wheel_impact": "impulse_N_s"}


@dataclass
class Case:
    """One generated case.

    Attributes
    ----------
    name : case name (a key of :data:`CASES`).
    concealed : list of (kind, params) hidden in the truth.
    nominal : Scenario  The engineer's model (without the concealed effects).
    truth : Scenario  What produced the recording (finer, other vehicle detail, effects).
    recording : DataFrame  ``time_s`` + sensors: filtered, sampled, noisy.
    clean : DataFrame  The same without noise (for the noise-only NRMSE).
    info : dict  Clock offset [s], speed error [-], noise levels [sensor units].
    """

    name: str
    concealed: list
    nominal: Scenario
    truth: Scenario
    recording: pd.DataFrame
    clean: pd.DataFrame
    info: dict = field(default_factory=dict)

    def expected(self) -> dict:
        """kind -> (parameter name, true value) for the recoverable parameters."""
        out = {}
        for kind, p in self.concealed:
            if kind == "track_irregularity" and p.get("source") != "harmonic":   # a random profile: its rms
                out[kind] = ("profile_rms_m", profile_rms_m(self.truth))
            elif kind == "wheel_impact":   # the band sees the impulse F·τ/2, not force and duration apart
                out[kind] = ("impulse_N_s", 0.5 * float(p["force_N"]) * float(p["duration_s"]))
            elif kind in RECOVER:
                out[kind] = (RECOVER[kind], float(p[RECOVER[kind]]))
        return out


def profile_rms_m(scenario: Scenario, wavelength_min_m: float | None = None) -> float:
    """rms [m] over the span of the vertical track irregularity of ``scenario``, its
    wavelengths below ``wavelength_min_m`` [m] (default: the shortest of the unknown-shape
    candidate, :func:`~trainbridge.diagnosis.candidates.profile_wavelengths_m`) taken out by a
    zero-phase low-pass in space — the part of a random profile that candidate can find."""
    from ..track import build_irregularity
    from ..train import build_train

    irr = build_irregularity(scenario, build_train(scenario))
    if irr is None:
        return 0.0
    return span_rms_m(lambda x: irr.value("vertical_m", x), scenario.total_length_m, wavelength_min_m)


def span_rms_m(profile, length_m: float, wavelength_min_m: float | None = None) -> float:
    """rms [m] over 0 ≤ x ≤ ``length_m`` of ``profile`` (a callable x [m] -> height [m]), its
    wavelengths below ``wavelength_min_m`` [m] (default the unknown-shape candidate's
    shortest) taken out by a zero-phase 4th-order Butterworth low-pass in space (sampled at
    0.05 m from 10 m before to 10 m after)."""
    from .candidates import PROFILE_MIN_WAVELENGTH_M

    dx = 0.05
    x = np.arange(-10.0, length_m + 10.0 + dx / 2, dx)
    lam = wavelength_min_m or PROFILE_MIN_WAVELENGTH_M
    sos = sps.butter(4, 1.0 / lam, btype="low", fs=1.0 / dx, output="sos")
    z = sps.sosfiltfilt(sos, profile(x))
    on = (x >= 0.0) & (x <= length_m)
    return float(np.sqrt(np.mean((z[on] - np.mean(z[on])) ** 2)))


def _emu_axle_cars(n_cars: int) -> list[dict]:
    """One sprung mass per axle with the planar car's static loads: sprung part = ¼ body +
    ½ bogie on the primary and secondary springs in series, wheelset unsprung."""
    from ..train import PlanarCar
    from ..vehicles import load_vehicle_preset

    pc = PlanarCar.from_preset(load_vehicle_preset("brazil_emu_car"))
    off = pc.axle_offsets_m
    gaps = list(np.diff(off)) + [pc.length_m - off[-1] + off[0]]
    k = 1.0 / (1.0 / pc.primary_k_N_per_m + 1.0 / (0.5 * pc.secondary_k_N_per_m))
    c = 1.0 / (1.0 / pc.primary_c_N_s_per_m + 1.0 / (0.5 * pc.secondary_c_N_s_per_m))
    ms = 0.25 * pc.car_body_mass_kg + 0.5 * pc.bogie_mass_kg
    cars = []
    for _ in range(n_cars):
        for g in gaps:
            cars.append({"model": "sprung_mass", "sprung_mass_kg": ms, "unsprung_mass_kg": pc.wheelset_mass_kg,
                         "stiffness_N_per_m": k, "damping_N_s_per_m": c, "length_m": float(g),
                         "wheel_radius_m": pc.wheel_radius_m})
    return cars, float(off[0])


def _true_car_file() -> str:
    """The truth's car of the ``planar`` cases: brazil_emu_car with :data:`TRUE_CAR_CHANGES`,
    written once per process to a temporary preset file (absolute path)."""
    import tempfile
    from pathlib import Path

    import tomli_w

    from ..vehicles import load_vehicle_preset

    global _TRUE_CAR
    if _TRUE_CAR is None or not Path(_TRUE_CAR).is_file():
        p = load_vehicle_preset("brazil_emu_car")
        for (sec, key), f in TRUE_CAR_CHANGES.items():
            p[sec][key] *= f
        p["name"] = "brazil_emu_car_as_built"
        p["description"] = "generator truth: brazil_emu_car with trainbridge.diagnosis.generator.TRUE_CAR_CHANGES"
        path = Path(tempfile.mkdtemp(prefix="trainbridge_truth_")) / "brazil_emu_car_as_built.toml"
        path.write_text(tomli_w.dumps(p))
        _TRUE_CAR = str(path)
    return _TRUE_CAR


_TRUE_CAR = None


def nominal_dict(vehicle: str = "sprung", n_cars: int = 3, speed_m_per_s: float = 22.222,
                 lead_in_m: float = 15.0) -> dict:
    """The nominal scenario of the generated cases (seed-002 bridge, 7 sensors)."""
    if vehicle == "sprung":
        cars, front = _emu_axle_cars(n_cars)
        lead = lead_in_m + front  # the first sprung mass sits where the planar car's first axle is
    elif vehicle == "planar":
        cars, lead = [{"model": "planar_car", "preset": "brazil_emu_car", "count": n_cars}], lead_in_m
    else:
        cars, lead = [{"model": "moving_force", "preset": "brazil_emu_car", "count": n_cars}], lead_in_m
    sensors = [{"name": "w_q1_m", "quantity": "displacement", "x_m": 7.5},
               {"name": "w_mid_m", "quantity": "displacement", "x_m": 15.0},
               {"name": "w_q3_m", "quantity": "displacement", "x_m": 22.5},
               {"name": "eps_q1_bottom", "quantity": "strain", "x_m": 7.5, "fibre_z_m": -1.2},
               {"name": "eps_mid_bottom", "quantity": "strain", "x_m": 15.0, "fibre_z_m": -1.2},
               {"name": "eps_q3_bottom", "quantity": "strain", "x_m": 22.5, "fibre_z_m": -1.2},
               {"name": "a_mid_m_per_s2", "quantity": "acceleration", "x_m": 15.0}]
    return {
        "meta": {"name": "diagnosis_nominal", "description": "seed-002 30 m span, 3 EMU cars: nominal model of the generated diagnosis cases"},
        "solver": {"dt_s": 0.002, "tail_s": 3.0},
        "bridge": {"spans_m": [L_M], "elements_per_span": 20, "youngs_modulus_Pa": 29.43e9, "second_moment_m4": 0.93,
                   "mass_per_length_kg_per_m": 9020.0, "n_modes": 10,
                   "zones": [{"x_start_m": 0.0, "x_end_m": 3.0, "second_moment_m4": 1.49, "mass_per_length_kg_per_m": 11386.0},
                             {"x_start_m": 27.0, "x_end_m": 30.0, "second_moment_m4": 1.49, "mass_per_length_kg_per_m": 11386.0}]},
        "train": {"speed_m_per_s": speed_m_per_s, "lead_in_m": lead, "cars": cars},
        "effects": {"damping": [{"ratio": 0.025, "kind": "rayleigh", "modes": [1, 2]}]},
        "sensors": sensors,
    }


def make_case(name: str, seed: int = 0, vehicle: str = "sprung", clock_offset_s: float = 0.3,
              speed_error: float = 0.015, fs_hz: float = 200.0, filter_hz: float = 40.0,
              noise: tuple = (0.01, 0.03), load_error: float = 0.0, lead_in_m: float = 15.0, tail_s: float = 3.0,
              overrides: dict | None = None, n_cars: int = 3) -> Case:
    """Generate case ``name`` (see :data:`CASES`).

    Parameters
    ----------
    name : str  Case name.
    seed : int  Noise seed.
    vehicle : "sprung" (nominal sprung masses, truth planar cars), "planar" (planar cars in
        both, the truth's from other data: :data:`TRUE_CAR_CHANGES`) or "moving_force".
    clock_offset_s : float  The recording starts this much earlier than the nominal says [s].
    speed_error : float  Truth speed = nominal × (1 + this) [-].
    fs_hz : float  Recording sampling rate [Hz].
    filter_hz : float  Corner of the causal 4th-order Butterworth anti-alias filter [Hz].
    noise : (float, float)  Noise std as a fraction of the channel peak: static channels,
        accelerations [-].
    load_error : float  The truth's train is 1 + this times as heavy as the nominal's
        (``train.load_factor``: every vehicle mass) [-].
    lead_in_m : float  Nominal lead-in: with the clock offset it sets the quiet approach,
        (lead_in_m / v + clock_offset_s) long [m].
    tail_s : float  Free vibration simulated (and recorded) after the last axle leaves [s].
    overrides : dict, optional  kind -> parameters replacing those of the case's concealed
        effect of that kind (e.g. ``{"elastic_bearings": {"stiffness_N_per_m": 1.5e8}}``).
    n_cars : int  EMU cars in the train (nominal and truth) [-].
    """
    from .. import run

    concealed = [(k, {**p, **(overrides or {}).get(k, {})}) for k, p in CASES[name]]
    nom = nominal_dict(vehicle, n_cars=n_cars, lead_in_m=lead_in_m)
    nom["solver"]["tail_s"] = tail_s
    context = CONTEXT.get(name, []) if vehicle != "moving_force" else []
    for kind, p in context:
        nom["effects"].setdefault(kind, []).append(dict(p))
    if any(k == "vehicle_bridge_interaction" for k, _ in concealed):
        nom["effects"]["vehicle_bridge_interaction"] = [{"enabled": False}]
    nominal = load_scenario(nom, source=f"<generated nominal {name}>")
    tr = nominal_dict(vehicle, n_cars=n_cars, lead_in_m=lead_in_m)
    v_true = tr["train"]["speed_m_per_s"] * (1 + speed_error)
    if vehicle == "sprung":
        tr["train"]["cars"] = [{"model": "planar_car", "preset": "brazil_emu_car", "count": n_cars}]
        tr["train"]["lead_in_m"] = nom["train"]["lead_in_m"] - _emu_axle_cars(1)[1]
    elif vehicle == "planar":
        tr["train"]["cars"] = [{"model": "planar_car", "preset": _true_car_file(), "count": n_cars}]
    tr["train"]["speed_m_per_s"] = v_true
    tr["train"]["load_factor"] = 1.0 + load_error
    tr["train"]["lead_in_m"] += clock_offset_s * v_true
    tr["bridge"].update(elements_per_span=60, n_modes=30)
    tr["solver"].update(dt_s=0.001, output_dt_s=0.001, tail_s=tail_s)
    for kind, p in context:
        tr["effects"].setdefault(kind, []).append(dict(p))
    for kind, p in concealed:
        if kind == "vehicle_bridge_interaction":
            continue  # the truth keeps its dynamic cars
        if kind == "damping":
            tr["effects"]["damping"] = [dict(p)]
        else:
            tr["effects"].setdefault(kind, []).append(dict(p))
    truth = load_scenario(tr, source=f"<generated truth {name}>")
    dt_flat = flat_resolving_step_s(truth, 32)  # a flat's impact needs a fine step (train.py)
    for e in truth.effects("wheel_impact"):       # the truth resolves an impact pulse (8 steps)
        dt_flat = min(dt_flat, e["duration_s"] / 8)
    if dt_flat < tr["solver"]["dt_s"]:  # a whole number of steps per recording sample
        dt = 1.0 / (fs_hz * np.ceil(1.0 / (fs_hz * max(dt_flat, 5e-5))))
        truth = truth.with_value("solver.dt_s", float(dt)).with_value("solver.output_dt_s", 0.0)
    res = run(truth)
    t = res.sensors["time_s"].to_numpy()
    fs_sim = 1.0 / np.median(np.diff(t))
    sos = sps.butter(4, filter_hz, btype="low", fs=fs_sim, output="sos")
    step = int(round(fs_sim / fs_hz))
    tr_rec = t[::step]
    rng = np.random.default_rng(seed)
    rec, clean, levels = {"time_s": tr_rec}, {"time_s": tr_rec}, {}
    for s in truth["sensors"]:
        x = sps.sosfilt(sos, res.sensors[s["name"]].to_numpy())[::step]
        frac = noise[1] if s["quantity"] == "acceleration" else noise[0]
        sig = frac * float(np.max(np.abs(x)))
        levels[s["name"]] = sig
        clean[s["name"]] = x
        rec[s["name"]] = x + rng.normal(0.0, sig, len(x))
    info = {"clock_offset_s": clock_offset_s, "speed_error": speed_error, "load_error": load_error, "speed_true_m_per_s": v_true,
            "noise_std": levels, "filter_hz": filter_hz, "fs_hz": fs_hz, "vehicle": vehicle, "seed": seed}
    return Case(name, concealed, nominal, truth, pd.DataFrame(rec), pd.DataFrame(clean), info)

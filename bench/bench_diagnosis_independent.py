"""The diagnosis on recordings of an independent simulator (issue 16, item 3).

The recordings come from ``bench/independent_planar_fe.py`` (plain numpy/scipy, no trainbridge
code; its model differs from trainbridge's nominal in form: Winkler track that spreads the
loads over the deck and onto the abutments, contact in series with the track, linearised
Hertz, all DOFs of a finer mesh, Rayleigh damping, Newmark, as-built cars, misplaced gauges,
another recording chain).  The nominal is what an engineer would write for trainbridge:
the generator's planar nominal (``trainbridge.diagnosis.generator.nominal_dict``) with the
case's nominal speed and train.

The cases, their seeds, clock offsets and speed errors were fixed in :data:`HELD_OUT` before
any diagnosis was run on them and have not been tuned since (held out); :data:`HELD_OUT_2`
is a second set, fixed the same way a session later.  The truth's Winkler track spreads the
wheel loads in every case: ``ballast_load_spreading``, where named, is scored apart from the
concealed effect, against the uniform spread of the same −3 dB wavenumber
(:func:`track_spread_equivalent_m`, 2.24 m).

    python bench/bench_diagnosis_independent.py --out /tmp/diag_indep [--set first|second] [CASE ...]

Writes, per case, ``recording.csv`` and ``nominal.toml`` (so that ``trainbridge diagnose
nominal.toml recording.csv`` repeats it) and the diagnosis; ``results.json`` and a confusion
table for all.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent))
import independent_planar_fe as ind  # noqa: E402

L_M = 30.0
#: held-out cases (fixed 2026-12-25 before the first diagnosis on them): concealed effect,
#: nominal speed [km/h], cars; the clock offset and speed error come from ``seed``
HELD_OUT: dict[str, dict] = {
    "control_120": {"speed_kmh": 120.0, "n_cars": 4, "seed": 101},
    "control_170_7cars": {"speed_kmh": 170.0, "n_cars": 7, "seed": 102},
    "stiffness_loss": {"speed_kmh": 140.0, "n_cars": 4, "seed": 103,
                       "bridge": {"stiffness_loss": (17.5, 22.5, 0.45)},
                       "expect": ("stiffness_loss", "fraction", 0.45)},
    "elastic_bearings": {"speed_kmh": 170.0, "n_cars": 4, "seed": 104,
                         "bridge": {"bearing_stiffness_N_per_m": 1.2e8},
                         "expect": ("elastic_bearings", "stiffness_N_per_m", 1.2e8)},
    "added_mass": {"speed_kmh": 100.0, "n_cars": 4, "seed": 105,
                   "bridge": {"added_mass_kg_per_m": 2700.0},
                   "expect": ("added_mass", "mass_per_length_kg_per_m", 2700.0)},
    "damping": {"speed_kmh": 130.0, "n_cars": 4, "seed": 106, "bridge": {"damping_ratio": 0.055},
                "expect": ("damping", "ratio", 0.055)},
    "rotational_restraint": {"speed_kmh": 110.0, "n_cars": 4, "seed": 107,
                             "bridge": {"rotational_restraint_N_m_per_rad": 1.5e9},
                             "expect": ("rotational_restraint", "stiffness_N_m_per_rad", 1.5e9)},
    "sensor_drift": {"speed_kmh": 120.0, "n_cars": 4, "seed": 108,
                     "drift": {"eps_mid_bottom": (1.5e-6, 5.0e-7)},
                     "expect": ("sensor_drift", "rate_per_s", 5.0e-7)},
    "random_irregularity": {"speed_kmh": 150.0, "n_cars": 4, "seed": 109, "irregularity_seed": 11,
                            "expect": ("track_irregularity", "profile_rms_m", None)},
    "speed_change": {"speed_kmh": 100.0, "n_cars": 4, "seed": 110, "acceleration_m_per_s2": -0.5,
                     "expect": ("speed_change", "acceleration_m_per_s2", -0.5)},
}
#: the second held-out set, fixed 2026-12-25 (session of stop 22) before any diagnosis ran on
#: it and before this session changed the diagnosis: other seeds, speeds, trains, magnitudes
#: and places than :data:`HELD_OUT` (whose cases the fixes of stop 21 were made on)
HELD_OUT_2: dict[str, dict] = {
    "control_90_5cars": {"speed_kmh": 90.0, "n_cars": 5, "seed": 201},
    "control_200": {"speed_kmh": 200.0, "n_cars": 4, "seed": 202},
    "stiffness_loss_quarter": {"speed_kmh": 160.0, "n_cars": 5, "seed": 203,
                               "bridge": {"stiffness_loss": (5.0, 9.0, 0.35)},
                               "expect": ("stiffness_loss", "fraction", 0.35)},
    "elastic_bearings_soft": {"speed_kmh": 120.0, "n_cars": 4, "seed": 204,
                              "bridge": {"bearing_stiffness_N_per_m": 8.0e7},
                              "expect": ("elastic_bearings", "stiffness_N_per_m", 8.0e7)},
    "added_mass_6cars": {"speed_kmh": 150.0, "n_cars": 6, "seed": 205,
                         "bridge": {"added_mass_kg_per_m": 1800.0},
                         "expect": ("added_mass", "mass_per_length_kg_per_m", 1800.0)},
    "damping_4pc": {"speed_kmh": 180.0, "n_cars": 4, "seed": 206, "bridge": {"damping_ratio": 0.04},
                    "expect": ("damping", "ratio", 0.04)},
    "rotational_restraint_8e8": {"speed_kmh": 140.0, "n_cars": 4, "seed": 207,
                                 "bridge": {"rotational_restraint_N_m_per_rad": 8.0e8},
                                 "expect": ("rotational_restraint", "stiffness_N_m_per_rad", 8.0e8)},
    "sensor_drift_w_q3": {"speed_kmh": 110.0, "n_cars": 4, "seed": 208,
                          "drift": {"w_q3_m": (2.0e-5, 1.5e-5)},
                          "expect": ("sensor_drift", "rate_per_s", 1.5e-5)},
    "random_irregularity_120": {"speed_kmh": 120.0, "n_cars": 4, "seed": 209, "irregularity_seed": 12,
                                "expect": ("track_irregularity", "profile_rms_m", None)},
    "speed_change_accelerating": {"speed_kmh": 90.0, "n_cars": 4, "seed": 210, "acceleration_m_per_s2": 0.4,
                                  "expect": ("speed_change", "acceleration_m_per_s2", 0.4)},
}
SETS = {"first": HELD_OUT, "second": HELD_OUT_2}
LEAD_IN_M = 15.0
TAIL_S = 3.0


#: every held-out case by name (the two sets' names differ)
CASES: dict[str, dict] = {**HELD_OUT, **HELD_OUT_2}


def make(name: str):
    """(nominal scenario dict, recording DataFrame, clean DataFrame, truth info) of a case."""
    from trainbridge.diagnosis.generator import nominal_dict

    c = CASES[name]
    rng = np.random.default_rng(c["seed"])
    clock_offset_s = float(rng.uniform(0.1, 0.4))
    speed_error = float(rng.uniform(-0.02, 0.02))
    v_nom = c["speed_kmh"] / 3.6
    v_true = v_nom * (1.0 + speed_error)
    irr = ind.german_low_disturbance(c["irregularity_seed"]) if "irregularity_seed" in c else None
    tr = ind.Train(n_cars=c["n_cars"], speed_m_per_s=v_true, lead_in_m=LEAD_IN_M + clock_offset_s * v_true,
                   acceleration_m_per_s2=c.get("acceleration_m_per_s2", 0.0), irregularity=irr)
    sensors = ind.default_sensors(rng)
    res = ind.simulate(ind.Bridge(**c.get("bridge", {})), tr, sensors, track=ind.Track(spread_loads=True), tail_s=TAIL_S)
    rec, clean = ind.record(res, seed=c["seed"], quantities={s.name: s.quantity for s in sensors}, drift=c.get("drift"))
    nominal = nominal_dict("planar", n_cars=c["n_cars"], speed_m_per_s=v_nom, lead_in_m=LEAD_IN_M)
    nominal["meta"]["name"] = f"independent_{name}"
    nominal["solver"]["tail_s"] = TAIL_S
    info = {"clock_offset_s": clock_offset_s, "speed_error": speed_error, "sensor_x_m": {s.name: s.x_m for s in sensors},
            "f1_true_hz": float(res.freqs_hz[0]), "track": res.info, "irregularity": irr}
    return nominal, pd.DataFrame(rec), pd.DataFrame(clean), info


#: the truth's own track physics, present in every case: its Winkler rail spreads each wheel
#: load over the deck (``Track(spread_loads=True)``), which the library's
#: ``ballast_load_spreading`` represents; scored apart from the concealed effect
TRACK_EFFECT = "ballast_load_spreading"


def track_spread_equivalent_m(track=None) -> float:
    """The length [m] of a uniform load spread whose transfer function |sin(ka/2)/(ka/2)|
    falls to 1/√2 at the same wavenumber k as the truth's Winkler spread 1/(1 + k⁴/(4β⁴))
    (the foundation pressure of a beam on elastic foundation under a point load; Hetényi
    1946, ch. 2): k = (4(√2 − 1))^¼ β, a = 2·1.3916/k (1.3916: sinc(x) = 1/√2)."""
    from scipy.optimize import brentq

    beta = (track or ind.Track(spread_loads=True)).beta_per_m
    k = (4.0 * (np.sqrt(2.0) - 1.0)) ** 0.25 * beta
    x = brentq(lambda u: np.sin(u) / u - 1.0 / np.sqrt(2.0), 0.5, 2.0)
    return 2.0 * x / k


def track_columns(res, truth: list) -> dict:
    """The truth's track (:data:`TRACK_EFFECT`) aside: whether it was named, its length
    against :func:`track_spread_equivalent_m`, and whether what else was chosen is the
    concealed effect (``identified_track_aside``)."""
    chosen = sorted(set(res["chosen"]))
    rest = [c for c in chosen if c != TRACK_EFFECT] or ["none"]
    length = next((t["parameters"]["length_m"] for t in res["chosen_terms"] if t["effect"] == TRACK_EFFECT), None)
    eq = track_spread_equivalent_m()
    return {"track_named": TRACK_EFFECT in chosen, "track_length_m": length, "track_equivalent_m": eq,
            "track_length_error_percent": None if length is None else 100.0 * (length - eq) / eq,
            "identified_track_aside": rest == truth}


def found_value(res, kind, pname, nominal, sensor=None):
    if kind == "sensor_drift":
        ch = res["alignment"]["channels"].get(sensor, {})
        return ch.get("drift_rate_per_s") if ch.get("drift_significant", True) else None
    for t in res["chosen_terms"]:
        if t["effect"] != kind:
            continue
        if pname == "profile_rms_m":
            from bench_diagnosis import fitted_profile_rms_m

            return fitted_profile_rms_m(nominal, t)
        if pname in t["parameters"]:
            return t["parameters"][pname]
    return None


def main(argv=None) -> int:
    import tomli_w

    from trainbridge.diagnosis import diagnose
    from trainbridge.diagnosis.generator import span_rms_m
    from trainbridge.diagnosis.model import prepare_fit_data
    from trainbridge.io import atomic_write_json
    from trainbridge.scenario import load_scenario

    ap = argparse.ArgumentParser()
    ap.add_argument("cases", nargs="*")
    ap.add_argument("--out", default="/tmp/bench_diagnosis_independent")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--set", choices=sorted(SETS), default="first", help="the held-out set when no CASE is given")
    a = ap.parse_args(argv)
    out = Path(a.out)
    rows = []
    for name in a.cases or list(SETS[a.set]):
        t0 = time.perf_counter()
        nominal, rec, clean, info = make(name)
        case_dir = out / name
        case_dir.mkdir(parents=True, exist_ok=True)
        rec.to_csv(case_dir / "recording.csv", index=False)
        (case_dir / "nominal.toml").write_text(tomli_w.dumps(nominal))
        t_sim = time.perf_counter() - t0
        res = diagnose(nominal, rec, case_dir / "diagnosis", workers=a.workers, recording_name=f"independent:{name}")
        sc = load_scenario(nominal)
        fit = prepare_fit_data(rec, sc)
        noise_only = float(np.mean(fit.nrmse(fit.resample_signals(clean["time_s"].to_numpy(), clean[fit.names].to_numpy().T))))
        exp = CASES[name].get("expect")
        truth = [exp[0]] if exp else ["none"]
        chosen = sorted(set(res["chosen"]))
        param = None
        if exp:
            true = span_rms_m(info["irregularity"], L_M) if exp[2] is None else exp[2]
            got = found_value(res, exp[0], exp[1], nominal, next(iter(CASES[name].get("drift", {})), None))
            param = {"parameter": exp[1], "true": true, "found": got,
                     "error_percent": None if got is None else 100.0 * (got - true) / abs(true)}
        before, after = res["nrmse"]["nominal_aligned"], res["nrmse"]["calibrated"]
        row = {"case": name, "truth": truth, "chosen": chosen, "identified": chosen == truth, "parameter": param,
               "terms": res["chosen_terms"], "verdict": res["explained"]["verdict"],
               "share_explained": res["explained"]["share_explained"], "excess_over_noise": res["explained"]["excess_over_noise"],
               "resembles": res["explained"]["resembles"], "where": res["explained"]["where"][:2],
               "nrmse_before": before, "nrmse_after": after, "nrmse_noise_only": noise_only,
               "misfit_cut_above_noise": (before - noise_only) / max(after - noise_only, 1e-12),
               "f1_true_hz": info["f1_true_hz"], "f1_recording_hz": res.get("features", {}).get("f1_recording_hz"),
               "clock_offset_s": info["clock_offset_s"], "speed_error": info["speed_error"],
               "speed_error_found_percent": res["alignment"]["speed_error_percent"],
               "wall_time_s": res["wall_time_s"], "simulate_s": t_sim, "simulations": res["simulations"],
               "sentences": res.get("sentences"), **track_columns(res, truth)}
        rows.append(row)
        print(json.dumps(row, default=str), flush=True)
        atomic_write_json(out / "results.json", {"rows": rows})
    from bench_diagnosis import print_tables

    def parameter_text(r):
        p = r["parameter"]
        return "-" if p is None else ("missing" if p["error_percent"] is None else f"{p['error_percent']:+.1f}")

    print_tables(rows, parameter_text)
    print(f"\nthe truth's track ({TRACK_EFFECT}, equivalent {track_spread_equivalent_m():.2f} m) aside:")
    for r in rows:
        tl = "-" if r["track_length_m"] is None else f"{r['track_length_m']:.2f} m ({r['track_length_error_percent']:+.0f} %)"
        print(f"  {r['case']:28s} identified {r['identified_track_aside']}, track named {r['track_named']} {tl}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

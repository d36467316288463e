"""Confusion matrix of the diagnosis over the concealed-effect generator's cases.

Usage::

    python bench/bench_diagnosis.py --vehicle moving_force --out /tmp/bench_diag [CASE ...]
    python bench/bench_diagnosis.py --vehicle sprung --out /tmp/bench_diag_sprung none track_irregularity
    python bench/bench_diagnosis.py --held-out --out /tmp/bench_diag_held_out   # HELD_OUT_GENERATOR

For each case: the effects chosen, the recovered parameter and its error, NRMSE of the
unaligned nominal, the aligned nominal, the calibrated model and of the noise alone (the
recording against its noise-free version, processed identically), the cut of the misfit
above the noise floor, and the wall time.  Writes ``results.json`` and prints tables.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np


#: effects that moving forces cannot show (no wheel dynamics): left out of the moving-force run
VEHICLE_EXCITED = {"track_irregularity", "random_irregularity", "wheel_flat", "ballast_load_spreading", "vehicle_bridge_interaction"}


#: held-out cases of the model-form-different generator (``--held-out``, planar cars: the
#: truth's cars from other data, 60 elements and 30 modes against 20 and 10, 1 ms, the
#: recording chain), fixed 2026-12-25 (stop 22) before any diagnosis ran on them: name ->
#: (generator case, noise seed, overrides of the concealed parameters, cars)
HELD_OUT_GENERATOR: dict[str, tuple] = {
    "none_s21": ("none", 21, {}, 4),
    "stiffness_loss_s22": ("stiffness_loss", 22, {"stiffness_loss": {"x_start_m": 16.0, "x_end_m": 21.0, "fraction": 0.30}}, 3),
    "elastic_bearings_s23": ("elastic_bearings", 23, {"elastic_bearings": {"stiffness_N_per_m": 2.5e8}}, 3),
    "added_mass_s24": ("added_mass", 24, {"added_mass": {"mass_per_length_kg_per_m": 1500.0}}, 5),
    "damping_s25": ("damping", 25, {"damping": {"ratio": 0.045}}, 3),
    "track_irregularity_s26": ("track_irregularity", 26, {"track_irregularity": {"amplitude_m": 1.0e-3, "wavelength_m": 11.0}}, 3),
    "ballast_load_spreading_s27": ("ballast_load_spreading", 27, {"ballast_load_spreading": {"length_m": 2.2}}, 3),
    "speed_change_s28": ("speed_change", 28, {"speed_change": {"acceleration_m_per_s2": 0.5}}, 3),
    "sensor_gain_s29": ("sensor_gain", 29, {"sensor_gain": {"sensor": "w_q3_m", "gain": 0.85}}, 3),
    "random_irregularity_s30": ("random_irregularity", 30, {"track_irregularity": {"seed": 31}}, 3),
}


def confusion(rows) -> str:
    """Confusion matrix: rows the concealed effects, columns what was chosen (counts)."""
    truths = sorted({"+".join(r["truth"]) for r in rows})
    chosen = sorted({"+".join(r["chosen"]) for r in rows} | set(truths))
    w = max(len(c) for c in chosen + truths) + 1
    lines = ["concealed \\ chosen".ljust(w) + " ".join(c[:10].rjust(10) for c in chosen)]
    for t in truths:
        cnt = [sum(1 for r in rows if "+".join(r["truth"]) == t and "+".join(r["chosen"]) == c) for c in chosen]
        lines.append(t.ljust(w) + " ".join(str(k).rjust(10) for k in cnt))
    return "\n".join(lines)


def case_metrics(case, res) -> dict:
    from trainbridge.diagnosis.model import prepare_fit_data

    fit = prepare_fit_data(case.recording, case.nominal)
    clean = fit.resample_signals(case.clean["time_s"].to_numpy(), case.clean[fit.names].to_numpy().T)
    noise_only = float(np.mean(fit.nrmse(clean)))
    truth_kinds = sorted({k for k, _ in case.concealed}) or ["none"]
    chosen = sorted(set(res["chosen"]))
    errors = {}
    for kind, (pname, true) in case.expected().items():
        got = None
        if kind == "sensor_offset":
            sensor = dict(case.concealed)[kind]["sensor"]
            got = res["alignment"]["channels"][sensor]["offset"]
        elif kind == "wheel_impact":
            from trainbridge.diagnosis.candidates import IMPACT_DURATION_S

            for t in res["chosen_terms"]:
                if t["effect"] == kind:
                    got = 0.5 * t["parameters"]["force_N"] * IMPACT_DURATION_S
        elif pname == "profile_rms_m":   # a random profile: the rms over the span of the fitted one
            for t in res["chosen_terms"]:
                if t["effect"] == kind:
                    got = fitted_profile_rms_m(case.nominal, t)
        elif kind == "sensor_drift":
            sensor = dict(case.concealed)[kind]["sensor"]
            got = res["alignment"]["channels"][sensor]["drift_rate_per_s"]
        else:
            for t in res["chosen_terms"]:
                if t["effect"] == kind and pname in t["parameters"]:
                    got = t["parameters"][pname]
        errors[kind] = {"parameter": pname, "true": true, "found": got,
                        "error_percent": None if got is None else 100.0 * (got - true) / abs(true)}
    before = res["nrmse"]["nominal_aligned"]
    after = res["nrmse"]["calibrated"]
    cut = (before - noise_only) / max(after - noise_only, 1e-12)
    return {"case": case.name, "truth": truth_kinds, "chosen": chosen, "identified": chosen == truth_kinds,
            "parameters": errors, "terms": res["chosen_terms"], "nrmse_nominal_unaligned": res["alignment"]["nrmse_nominal_unaligned"],
            "nrmse_before": before, "nrmse_after": after, "nrmse_noise_only": noise_only,
            "misfit_cut_above_noise": cut, "wall_time_s": res["wall_time_s"], "simulations": res["simulations"],
            "speed_error_found_percent": res["alignment"]["speed_error_percent"],
            "time_offset_found_s": res["alignment"]["time_offset_s"],
            "load_factor_aligned": res["alignment"].get("load_factor"), "load_factor_final": res.get("load_factor_final")}


def fitted_profile_rms_m(nominal, term: dict) -> float:
    """rms [m] over the span of a chosen track-irregularity term (the way
    ``generator.profile_rms_m`` measures the truth's): the unknown-shape profile run through
    the nominal, a single harmonic as amplitude/√2."""
    if "harmonics" not in term["parameters"]:
        return term["parameters"]["amplitude_m"] / np.sqrt(2)
    from trainbridge.diagnosis.candidates import Context, apply, library
    from trainbridge.diagnosis.generator import profile_rms_m
    from trainbridge.scenario import load_scenario

    sc = load_scenario(nominal)
    ctx = Context.of(sc)
    return profile_rms_m(apply(sc, library(ctx)["track_profile"], term["parameters"], ctx))


def main(argv=None) -> int:
    from trainbridge.diagnosis import diagnose
    from trainbridge.diagnosis.generator import CASES, make_case
    from trainbridge.io import atomic_write_json

    ap = argparse.ArgumentParser()
    ap.add_argument("cases", nargs="*")
    ap.add_argument("--vehicle", default="moving_force", choices=("moving_force", "sprung", "planar"))
    ap.add_argument("--out", default="/tmp/bench_diagnosis")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cars", type=int, default=3, help="EMU cars in the generated train (nominal and truth)")
    ap.add_argument("--load-tolerance", type=float, default=0.10, help="bound of the fitted train load factor [-]")
    ap.add_argument("--held-out", action="store_true", help="the held-out cases (HELD_OUT_GENERATOR), planar cars; "
                                                             "their own seeds and trains")
    a = ap.parse_args(argv)
    if a.held_out:
        a.vehicle = "planar"
        names = a.cases or list(HELD_OUT_GENERATOR)
    else:
        names = a.cases or [n for n in CASES if a.vehicle != "moving_force" or not {k for k, _ in CASES[n]} & VEHICLE_EXCITED]
    out = Path(a.out)
    rows = []
    for name in names:
        t0 = time.perf_counter()
        if a.held_out:
            gen, seed, overrides, cars = HELD_OUT_GENERATOR[name]
            case = make_case(gen, seed=seed, vehicle="planar", n_cars=cars, overrides=overrides)
        else:
            case = make_case(name, seed=a.seed, vehicle=a.vehicle, n_cars=a.cars)
        res = diagnose(case.nominal, case.recording, out / name, workers=a.workers, recording_name=f"generated:{name}",
                       load_tolerance=a.load_tolerance)
        m = case_metrics(case, res)
        m["case"] = name
        m["case_total_s"] = time.perf_counter() - t0
        rows.append(m)
        print(json.dumps(m), flush=True)
        atomic_write_json(out / "results.json", {"vehicle": a.vehicle, "seed": a.seed, "rows": rows})
    print_tables(rows, lambda r: ", ".join(f"{k}:{v['error_percent']:+.1f}" if v["error_percent"] is not None else f"{k}:missing"
                                           for k, v in r["parameters"].items()))
    return 0


def print_tables(rows, parameter_text) -> None:
    """One line per case (``parameter_text(row)``: the parameter errors) and the confusion table."""
    print(f"\n{'case':28s} | chosen | ok | param err % | NRMSE aligned/cal/noise | cut | wall s")
    for r in rows:
        print(f"{r['case']:28s} | {'+'.join(r['chosen'])} | {r['identified']} | {parameter_text(r)} | {r['nrmse_before']:.4f}/"
              f"{r['nrmse_after']:.4f}/{r['nrmse_noise_only']:.4f} | {r['misfit_cut_above_noise']:.1f} | {r['wall_time_s']:.0f}")
    print("\nconfusion (row: concealed, columns: chosen)\n" + confusion(rows))


if __name__ == "__main__":
    sys.exit(main())

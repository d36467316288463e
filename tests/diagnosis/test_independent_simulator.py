"""The independent reference simulator of the diagnosis bench (bench/independent_planar_fe.py):
independent of trainbridge's code, right on closed forms, and in agreement with trainbridge
where both model the same physics (the cross-check that lets its recordings stand for field
data whose differences are model form, not a bug)."""
from __future__ import annotations

import ast
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench"
sys.path.insert(0, str(BENCH))
import independent_planar_fe as ind  # noqa: E402


def test_imports_nothing_of_trainbridge():
    tree = ast.parse((BENCH / "independent_planar_fe.py").read_text())
    mods = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    mods |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    assert not mods & {"trainbridge", "exudyn_models", "exudyn"}, mods
    assert mods <= {"__future__", "time", "tomllib", "dataclasses", "pathlib", "numpy", "scipy"}, mods


def test_beam_closed_forms():
    """Uniform pinned beam: f_n = n²π/(2L²)·√(EI/m) (Euler-Bernoulli) within 1e-4 for n = 1..3;
    midspan static deflection under a point load P·L³/(48·EI) within 1e-9 (cubic elements
    are exact for point loads at nodes)."""
    br = ind.Bridge(end_zone_m=0.0, n_elements=48)
    fe = ind.BeamFE(br)
    EI, m, L = br.youngs_modulus_Pa * br.second_moment_m4, br.mass_per_length_kg_per_m, br.span_m
    for n in (1, 2, 3):
        exact = n * n * np.pi / (2 * L * L) * np.sqrt(EI / m)
        assert fe.freqs_hz[n - 1] == pytest.approx(exact, rel=1e-4)
    row = fe.row(15.0)
    w = row @ np.linalg.solve(fe.K, -1.0e5 * row)
    assert w == pytest.approx(-1.0e5 * L**3 / (48 * EI), rel=1e-9)


def test_winkler_track_and_kernel():
    """The track under a wheel against Hetényi's (1946) closed forms for a rail on an elastic
    foundation of modulus k_f: the point stiffness 8·EI·β³ equals P/w(0) = 2·k_f/β (a second
    form of the same solution), and the foundation-pressure kernel transfers a wavenumber k as
    1/(1 + k⁴/(4β⁴)) (the Fourier transform of the beam equation): within 1e-3 at k = 0.5, 1, 2 β
    (measured 4e-5 … 1e-4), symmetric (no sine part)."""
    tr = ind.Track()
    k_f = 1.0 / (1.0 / tr.pad_N_per_m + 1.0 / tr.ballast_N_per_m) / tr.sleeper_spacing_m
    beta = tr.beta_per_m
    assert tr.point_stiffness_N_per_m == pytest.approx(2.0 * k_f / beta, rel=1e-12)
    xi, w = ind.winkler_kernel(beta)
    assert w.sum() == pytest.approx(1.0, rel=1e-12)
    for k in (0.5 * beta, beta, 2.0 * beta):
        assert np.sum(w * np.cos(k * xi)) == pytest.approx(1.0 / (1.0 + k**4 / (4 * beta**4)), abs=1e-3)
        assert abs(np.sum(w * np.sin(k * xi))) < 1e-12


def test_agrees_with_trainbridge_on_the_same_physics():
    """Two planar cars, 120 km/h, same bridge and cars, rigid track (the nominal's form): midspan
    and quarter-span deflection within 0.2 % of the peak, strains within 1 %, midspan
    acceleration below 20 Hz within 1 % (measured 2026-12-25: 0.05-0.07 %, 0.34-0.49 %, 0.19 %; the
    differences: linearised against full Hertz contact, all DOFs against 30 modes, Newmark against
    generalized-alpha)."""
    pytest.importorskip("exudyn")
    from scipy import signal as sps

    from trainbridge import load_scenario, run
    from trainbridge.diagnosis.generator import nominal_dict

    v = 120 / 3.6
    nd = nominal_dict("planar", n_cars=2, speed_m_per_s=v, lead_in_m=10.0)
    nd["solver"].update(dt_s=0.001, output_dt_s=0.001, tail_s=1.0)
    nd["bridge"].update(elements_per_span=48, n_modes=30)
    tb = run(load_scenario(nd)).sensors
    r = ind.simulate(ind.Bridge(), ind.Train(n_cars=2, speed_m_per_s=v, lead_in_m=10.0), ind.default_sensors(),
                     track=ind.Track(rigid=True), dt_s=0.001, tail_s=1.0, car_factors={})
    t = tb["time_s"].to_numpy()
    sos = sps.butter(4, 20.0, fs=1000.0, output="sos")
    for name, y in r.sensors.items():
        yi, yt = np.interp(t, r.time_s, y), tb[name].to_numpy()
        if name.startswith("a_"):
            yi, yt = sps.sosfiltfilt(sos, yi), sps.sosfiltfilt(sos, yt)
        tol = {"w": 0.002, "e": 0.01, "a": 0.01}[name[0]]
        assert np.max(np.abs(yi - yt)) < tol * np.max(np.abs(yt)), name


@pytest.mark.slow
@pytest.mark.exudyn
@pytest.mark.parametrize("name", ["control_120", "elastic_bearings", "elastic_bearings_soft"])
def test_held_out_recordings_of_the_independent_simulator(name, tmp_path):
    """Three of the held-out cases of bench/bench_diagnosis_independent.py (docs/diagnosis.md):
    the control says "none"; the bearings of 1.2e8 N/m (f1 −14.5 %, first set) and of 8e7 N/m
    (f1 −20 %, second set) are named, within 15 %, with the misfit above the noise cut at
    least 3×, and nothing else named but the truth's own track (its Winkler rail spreads the
    loads: ``ballast_load_spreading``, scored apart, within 30 % of the uniform spread of the
    same −3 dB wavenumber, 2.24 m).  Measured 25 Dec 2026: first set −2.7 %, 6.0× alone (before
    the candidate calibrated the rail over the joints it chose a stiffness loss), −0.6 % +
    spreading 2.35 m, 29.7× with the second candidates chosen by the remainder; second set
    "unexplained" before the near-miss pairs (bearings alone 79 %, the accelerometer on the
    span a little worse), bearings −0.2 % + spreading 2.39 m (+7 %), 16.9× after."""
    from bench_diagnosis_independent import CASES, TRACK_EFFECT, make, track_spread_equivalent_m

    from trainbridge.diagnosis import diagnose
    from trainbridge.diagnosis.model import prepare_fit_data
    from trainbridge.scenario import load_scenario

    nominal, rec, clean, info = make(name)
    res = diagnose(nominal, rec, tmp_path)
    rest = [c for c in res["chosen"] if c != TRACK_EFFECT] or ["none"]
    for t in res["chosen_terms"]:
        if t["effect"] == TRACK_EFFECT:
            assert t["parameters"]["length_m"] == pytest.approx(track_spread_equivalent_m(), rel=0.30)
    exp = CASES[name].get("expect")
    if exp is None:
        assert rest == ["none"], res["hypotheses"]
        return
    assert rest == [exp[0]], res["hypotheses"]
    found = next(t["parameters"][exp[1]] for t in res["chosen_terms"] if t["effect"] == exp[0])
    assert found == pytest.approx(exp[2], rel=0.15)
    fit = prepare_fit_data(rec, load_scenario(nominal))
    noise = float(np.mean(fit.nrmse(fit.resample_signals(clean["time_s"].to_numpy(), clean[fit.names].to_numpy().T))))
    cut = (res["nrmse"]["nominal_aligned"] - noise) / (res["nrmse"]["calibrated"] - noise)
    assert cut >= 3.0

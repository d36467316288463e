"""The track irregularity of unknown shape (candidate ``track_profile``): its Fourier basis,
its regularised least squares, and its scenario edit (no engine needed)."""
import numpy as np
import pytest

from trainbridge.diagnosis.calibrate import ridge_gcv
from trainbridge.diagnosis.candidates import (PROFILE_MARGIN_M, PROFILE_MIN_WAVELENGTH_M, Context, apply, library,
                                              profile_wavelengths_m)
from trainbridge.diagnosis.generator import nominal_dict, profile_rms_m
from trainbridge.scenario import load_scenario


def test_basis_is_the_fourier_series_of_the_span_and_its_margins():
    lam = profile_wavelengths_m(30.0)
    W = 30.0 + 2 * PROFILE_MARGIN_M
    np.testing.assert_allclose(lam, W / np.arange(1, len(lam) + 1))
    assert lam[-1] >= PROFILE_MIN_WAVELENGTH_M > W / (len(lam) + 1)
    assert len(profile_wavelengths_m(500.0)) == 16          # capped: the cost is two runs per term


def test_ridge_gcv_recovers_a_noisy_linear_model_and_tends_to_least_squares():
    """GCV on a well-posed problem (60 columns, 6000 rows, noise 1 % of the signal) keeps the
    coefficients within 2 % rms of the truth and uses nearly all 60 parameters; an exact
    system is solved exactly (α → its smallest grid value)."""
    rng = np.random.default_rng(0)
    D = rng.normal(size=(6000, 60))
    c_true = rng.normal(size=60)
    r = D @ c_true
    c, alpha, dof = ridge_gcv(D, r + rng.normal(scale=0.01 * r.std(), size=r.size))
    assert np.sqrt(np.mean((c - c_true) ** 2)) < 0.02 * np.sqrt(np.mean(c_true**2))
    assert dof > 58
    c0, *_ = np.linalg.lstsq(D, r, rcond=None)
    c_exact, _, _ = ridge_gcv(D, r)
    np.testing.assert_allclose(c_exact, c0, rtol=1e-6, atol=1e-9)


def test_ridge_gcv_shrinks_an_ill_posed_problem():
    """Two nearly equal columns and a noisy target: GCV keeps the coefficients bounded where
    plain least squares blows them up (Tikhonov's purpose)."""
    rng = np.random.default_rng(1)
    a = rng.normal(size=2000)
    D = np.column_stack([a, a + 1e-6 * rng.normal(size=2000)])
    r = a + 0.1 * rng.normal(size=2000)
    c, _, dof = ridge_gcv(D, r)
    c0, *_ = np.linalg.lstsq(D, r, rcond=None)
    assert np.abs(c0).max() > 100 * np.abs(c).max()
    assert c.sum() == pytest.approx(1.0, abs=0.02) and dof < 1.5


def test_profile_apply_is_a_sum_of_harmonic_entries_with_the_stated_rms():
    """The calibrated profile is a scenario edit: one harmonic entry per term; a single 2 mm
    term of 8 m (an integer number of waves on the 40 m period, ~3.75 on the span) has the
    rms 2 mm / √2 over the span within 3 % (the span holds a non-integer number of waves)."""
    sc = load_scenario(nominal_dict("planar"))
    ctx = Context.of(sc)
    cand = library(ctx)["track_profile"]
    assert cand.kind == "track_irregularity" and cand.k == 2 * len(profile_wavelengths_m(30.0))
    out = apply(sc, cand, {"harmonics": [[8.0, 2e-3, 0.3], [5.0, 0.0, 0.0]]}, ctx)
    entries = out.effects("track_irregularity")
    assert [e["wavelength_m"] for e in entries] == [8.0, 5.0]
    assert profile_rms_m(out, wavelength_min_m=1.0) == pytest.approx(2e-3 / np.sqrt(2), rel=0.03)


def test_ridge_solution_spans_the_path_from_least_squares_to_zero():
    """The Tikhonov solution along the path the profile is run on: at α → 0 the least-squares
    solution (tr H = number of columns), at GCV's own α what ridge_gcv returns, at a large α
    nearly zero (tr H → 0)."""
    from trainbridge.diagnosis.calibrate import ridge_solution

    rng = np.random.default_rng(3)
    D = rng.normal(size=(400, 6))
    r = D @ np.array([1.0, -2.0, 0.5, 0.0, 3.0, -1.0]) + rng.normal(scale=0.1, size=400)
    c0, dof0 = ridge_solution(D, r, 1e-12)
    assert np.allclose(c0, np.linalg.lstsq(D, r, rcond=None)[0], atol=1e-9) and dof0 == pytest.approx(6.0, abs=1e-9)
    c_g, a_g, dof_g = ridge_gcv(D, r)
    c1, dof1 = ridge_solution(D, r, a_g)
    assert np.allclose(c1, c_g, atol=1e-12) and dof1 == pytest.approx(dof_g, rel=1e-12)
    c_big, dof_big = ridge_solution(D, r, 1e6 * np.linalg.norm(D, 2) ** 2)
    assert np.max(np.abs(c_big)) < 1e-4 and dof_big < 1e-4

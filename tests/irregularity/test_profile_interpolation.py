"""Irregularity profiles: smooth interpolation with consistent slope."""
import numpy as np
import pytest

from trainbridge.irregularity import TrackIrregularity


def test_spline_follows_a_sampled_sine_with_its_slope():
    """20 samples per wavelength: value within 0.1 % and slope within 1 % of the sine."""
    lam, A = 4.0, 2e-3
    prof = TrackIrregularity.harmonic("vertical_m", A, lam, 0.0, 40.0, points_per_wavelength=20)
    x = np.linspace(5.0, 35.0, 997)
    k = 2 * np.pi / lam
    assert prof.value("vertical_m", x) == pytest.approx(A * np.sin(k * x), abs=1e-3 * A)
    assert prof.slope("vertical_m", x) == pytest.approx(A * k * np.cos(k * x), abs=1e-2 * A * k)


def test_slope_is_the_derivative_of_the_value():
    rng = np.random.default_rng(1)
    prof = TrackIrregularity(np.arange(0, 10.01, 0.1), {"vertical_m": 1e-3 * rng.standard_normal(101)})
    x = np.linspace(0.5, 9.5, 301)
    h = 1e-6
    fd = (prof.value("vertical_m", x + h) - prof.value("vertical_m", x - h)) / (2 * h)
    assert prof.slope("vertical_m", x) == pytest.approx(fd, rel=1e-5, abs=1e-9)
    assert prof.value("vertical_m", [-1.0, 11.0]) == pytest.approx([0.0, 0.0])


def test_values_at_reads_every_component_as_value_does():
    """The vector-valued spline of TrackIrregularity.values_at (one call for the four
    components the 3D contact reads) equals the per-component splines of value, to
    round-off; absent components and stations outside the samples are 0."""
    import numpy as np

    from trainbridge.irregularity.profile import TrackIrregularity

    x = np.linspace(-10.0, 100.0, 301)
    rng = np.random.default_rng(7)
    irr = TrackIrregularity(x, {"vertical_m": 1e-3 * rng.normal(size=x.size),
                                "alignment_m": 1e-3 * rng.normal(size=x.size)})
    q = rng.uniform(-30.0, 130.0, 500)
    comps = ("alignment_m", "gauge_m", "vertical_m", "cross_level_m")
    v = irr.values_at(comps, q)
    assert v.shape == (4, q.size)
    for i, c in enumerate(comps):
        np.testing.assert_allclose(v[i], irr.value(c, q), rtol=0, atol=1e-18)
    assert not v[1].any() and not v[3].any()
    outside = (q < x[0]) | (q > x[-1])
    assert outside.any() and not v[:, outside].any()


def test_a_measured_profile_is_windowed_by_x_start_and_x_end(tmp_path):
    """``x_start_m`` / ``x_end_m`` of a ``csv`` irregularity keep only the stations inside
    (until 25 Dec 2026 they were silently ignored for measured profiles); a window without two
    stations is one clear error naming the field."""
    import pandas as pd

    from trainbridge.diagnosis.generator import nominal_dict
    from trainbridge.errors import InputError
    from trainbridge.scenario import load_scenario
    from trainbridge.track import build_irregularity
    from trainbridge.train import build_train

    x = np.arange(-60.0, 120.0, 0.1)
    pd.DataFrame({"x_m": x, "vertical_m": 1e-3 * np.sin(2 * np.pi * x / 7.0)}).to_csv(tmp_path / "p.csv", index=False)

    def irregularity(**window):
        d = nominal_dict("planar", n_cars=1)
        d["effects"]["track_irregularity"] = [{"source": "csv", "file": str(tmp_path / "p.csv"), **window}]
        sc = load_scenario(d)
        return build_irregularity(sc, build_train(sc))

    probe = np.array([-20.0, -4.0, 10.0, 33.0, 50.0])
    full = irregularity().value("vertical_m", probe)
    win = irregularity(x_start_m=-5.0, x_end_m=35.0).value("vertical_m", probe)
    inside = (probe >= -5.0) & (probe <= 35.0)
    assert np.allclose(win[inside], full[inside], atol=1e-12) and np.all(np.abs(full[~inside]) > 1e-5)
    assert np.all(win[~inside] == 0.0)
    with pytest.raises(InputError, match="x_start_m/x_end_m"):
        irregularity(x_start_m=500.0, x_end_m=600.0)

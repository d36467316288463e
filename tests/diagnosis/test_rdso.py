"""Diagnosis of the RDSO 45.7 m truss recordings (needs ../shared/data/rdso_45m_truss)."""
import pytest

from trainbridge.io.rdso import rdso_dir

pytestmark = [pytest.mark.exudyn, pytest.mark.rdso, pytest.mark.slow]


@pytest.fixture(scope="module")
def have_data():
    if not (rdso_dir() / "bridge.json").is_file():
        pytest.skip("RDSO data set not found at ../shared/data/rdso_45m_truss (set TRAINBRIDGE_SHARED)")


def test_rdso_70kmh_beam_alignment_and_offsets(have_data, tmp_path):
    """The raw displacement transducers have arbitrary zeros (README: d5 ≈ 9.67 mm,
    d6 ≈ 18.29 mm, positive down): the alignment must find them as sensor offsets, and the
    speed must come out near the README's influence-line fit (72.8 km/h)."""
    from trainbridge.diagnosis import diagnose
    from trainbridge.diagnosis.rdso import rdso_case

    sc, rec = rdso_case(70, "beam")
    res = diagnose(sc, rec, tmp_path, f_cut_hz=15.0, max_sims=20)
    ch = res["alignment"]["channels"]
    assert ch["d5_m"]["offset"] == pytest.approx(-9.67e-3, abs=0.3e-3)
    assert ch["d6_m"]["offset"] == pytest.approx(-18.29e-3, abs=0.3e-3)
    # each zero is named: as an offset, or as the value at t_ref of a drift found on that
    # channel (align_with_drift: a drifting channel's offset is part of its drift)
    named = {h["parameters"]["sensor"] for h in res["hypotheses"] if h["effect"] in ("sensor_offset", "sensor_drift")}
    assert {"d5_m", "d6_m"} <= named, res["hypotheses"]
    assert {"sensor_offset", "sensor_drift"} & set(res["chosen"])
    assert res["speed_m_per_s_final"] * 3.6 == pytest.approx(72.8, rel=0.03)

"""The choice of second effects (trainbridge.diagnosis.diagnose.second_candidates): engine-free."""
import numpy as np

from trainbridge.diagnosis.calibrate import Evaluation, Fitted
from trainbridge.diagnosis.diagnose import second_candidates


def _fitted(r):
    return Fitted([], Evaluation(r=r, m=np.zeros_like(r), tau_s=0.0, gains=np.ones(r.shape[0])), 1, 0.0)


def test_second_candidates_ranks_by_the_remainder_not_by_the_nominal_misfit():
    """A row whose own change matches what the first effect left is chosen before one that
    changed the model more (and fitted the nominal's misfit better) in another direction,
    and a row that changed nothing is never chosen."""
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 1.0, 400)
    none_r = rng.normal(size=(3, t.size))
    along = np.vstack([np.sin(40 * t), np.zeros_like(t), np.sin(40 * t)])     # what the first left
    across = np.vstack([np.zeros_like(t), np.cos(3 * t), np.zeros_like(t)])    # elsewhere
    first = _fitted(0.8 * along + 0.01 * rng.normal(size=along.shape))
    rows = [{"key": "big_elsewhere", "_fit": _fitted(none_r - 5.0 * across)},
            {"key": "matches", "_fit": _fitted(none_r - 0.3 * along)},
            {"key": "nothing", "_fit": _fitted(none_r.copy())}]
    picked = second_candidates(first, _fitted(none_r), rows, 2)
    assert [r["key"] for r in picked][0] == "matches"
    assert "nothing" not in [r["key"] for r in picked]

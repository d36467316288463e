"""The calibration pool of the diagnosis: a worker that dies says what to do."""
import os

import pytest

from trainbridge.diagnosis.candidates import Candidate
from trainbridge.diagnosis.diagnose import _run_all


class _DiesWhenUnpickled:
    """A task argument whose unpickling in the worker ends that process at once (as the
    bootstrap error of a script without a main guard, or the out-of-memory killer, does)."""

    def __reduce__(self):
        return (os._exit, (3,))


def test_a_dead_worker_is_reported_with_the_main_guard_hint():
    cand = Candidate("probe", "probe")
    tasks = [(_DiesWhenUnpickled(), [], cand, 1), (_DiesWhenUnpickled(), [], cand, 1)]
    with pytest.raises(RuntimeError, match=r'if __name__ == "__main__".*workers=1'):
        _run_all(tasks, workers=2)


class _Raises:
    """A task argument whose unpickling in the worker raises (a worker without trainbridge's
    dependencies, a version mismatch)."""

    def __reduce__(self):
        return (int, ("not a number",))


def test_dask_calibration_failure_names_the_candidate_and_the_cluster():
    distributed = pytest.importorskip("distributed")
    cand = Candidate("probe", "probe")
    tasks = [(_Raises(), [], cand, 1), (_Raises(), [], cand, 1)]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        with pytest.raises(RuntimeError, match=r"calibration of probe failed on the Dask cluster at tcp://"):
            _run_all(tasks, workers=2, client=client)


def test_diagnose_scheduler_not_reachable_is_one_clear_error():
    pytest.importorskip("distributed")
    from trainbridge.cluster import dask_client
    from trainbridge.errors import InputError

    with pytest.raises(InputError, match="no Dask scheduler reachable"):
        dask_client("tcp://127.0.0.1:9", timeout_s=2.0)


@pytest.mark.slow
@pytest.mark.exudyn
def test_diagnosis_on_a_dask_cluster_equals_the_local_one(tmp_path):
    """The same case diagnosed with local worker processes and on a Dask LocalCluster of two
    worker processes (tasks and results cross process borders as on a real cluster): the same
    effect, parameters and misfits to round-off (rtol 1e-12)."""
    distributed = pytest.importorskip("distributed")
    from trainbridge.diagnosis import diagnose
    from trainbridge.diagnosis.generator import make_case

    case = make_case("added_mass", seed=4, vehicle="moving_force")
    local = diagnose(case.nominal, case.recording, workers=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        remote = diagnose(case.nominal, case.recording, client=client)
    assert remote["calibrated_on"].startswith("Dask cluster at tcp://")
    assert remote["chosen"] == local["chosen"] == ["added_mass"]
    for a, b in zip(remote["chosen_terms"], local["chosen_terms"]):
        assert a["effect"] == b["effect"]
        for k, v in a["parameters"].items():
            assert v == pytest.approx(b["parameters"][k], rel=1e-12), k
    for k in ("nominal_aligned", "calibrated"):
        assert remote["nrmse"][k] == pytest.approx(local["nrmse"][k], rel=1e-12)
    assert remote["simulations"] == local["simulations"]

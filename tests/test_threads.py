"""The thread policy of :mod:`flutterlab.threads` (issue 18); no timing, only the counts."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg  # noqa: F401  (its BLAS is loaded, as in the solvers)
from threadpoolctl import threadpool_info, threadpool_limits

from flutterlab import threads
from flutterlab.errors import ModelError


def _blas_counts() -> set[int]:
    return {d["num_threads"] for d in threadpool_info() if d["user_api"] == "blas"}


@pytest.fixture
def two_blas_threads():
    """BLAS at 2 threads for the test (the suite runs with OPENBLAS_NUM_THREADS=1), so that a
    limit to one and its restoration are visible."""
    with threadpool_limits(limits=2, user_api="blas"):
        assert _blas_counts() == {2}
        yield


def test_available_cores_is_the_affinity_mask():
    n = threads.available_cores()
    assert n >= 1
    if hasattr(os, "sched_getaffinity"):
        assert n == len(os.sched_getaffinity(0))


def test_budget_is_capped_by_the_variable(monkeypatch):
    monkeypatch.delenv(threads.THREADS_ENV, raising=False)
    assert threads.thread_budget() == threads.available_cores()
    monkeypatch.setenv(threads.THREADS_ENV, "1")
    assert threads.thread_budget() == 1
    monkeypatch.setenv(threads.THREADS_ENV, " 100000 ")
    assert threads.thread_budget() == threads.available_cores()
    for bad in ("0", "-2", "two", "1.5"):
        monkeypatch.setenv(threads.THREADS_ENV, bad)
        with pytest.raises(ModelError, match="FLUTTERLAB_THREADS must be a positive integer"):
            threads.thread_budget()


def test_numba_threads_follow_the_policy(monkeypatch):
    import numba

    monkeypatch.delenv(threads.THREADS_ENV, raising=False)
    expected = min(threads.available_cores(), numba.config.NUMBA_NUM_THREADS)
    assert threads.numba_threads() == expected
    before = numba.get_num_threads()
    try:
        assert threads.set_numba_threads() == expected == numba.get_num_threads()
        monkeypatch.setenv(threads.THREADS_ENV, "1")
        assert threads.numba_threads() == 1
        with threads.parallel_kernels() as n:
            assert n == 1 == numba.get_num_threads()
    finally:
        numba.set_num_threads(before)


def test_single_blas_threads_limits_and_restores(two_blas_threads):
    with threads.single_blas_threads():
        assert _blas_counts() == {1}
        with threads.single_blas_threads():  # nested: the outer block keeps the limit
            assert _blas_counts() == {1}
        assert _blas_counts() == {1}
    assert _blas_counts() == {2}

    @threads.single_blas_threads()
    def inside():
        return _blas_counts()

    assert inside() == {1} and _blas_counts() == {2}
    with pytest.raises(RuntimeError), threads.single_blas_threads():
        raise RuntimeError("restored on errors too")
    assert _blas_counts() == {2}


_SEVERAL = """
import json, threading
import scipy.linalg
from threadpoolctl import threadpool_info
from flutterlab import threads

def counts():
    return sorted({d["num_threads"] for d in threadpool_info() if d["user_api"] == "blas"})

entered, release, seen = threading.Barrier(3, timeout=60), threading.Event(), []

def work():
    with threads.single_blas_threads():
        entered.wait()
        release.wait(60)
        seen.append(counts())

before = counts()
ts = [threading.Thread(target=work) for _ in range(2)]
for t in ts:
    t.start()
entered.wait()
during = counts()
release.set()
for t in ts:
    t.join()
print(json.dumps({"before": before, "during": during, "seen": seen, "after": counts(),
                  "alive": [t.is_alive() for t in ts]}))
"""


def test_single_blas_threads_from_several_threads():
    """Overlapping blocks in two threads: one BLAS thread until the last of them leaves.  In a
    process started with 2 BLAS threads (OpenBLAS started with one and raised to two later
    ignores a limit set from another thread)."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="2")
    out = subprocess.run([sys.executable, "-c", _SEVERAL], env=env, capture_output=True,
                         text=True, timeout=120, check=True)
    doc = json.loads(out.stdout.strip().splitlines()[-1])
    assert doc == {"before": [2], "during": [1], "seen": [[1], [1]], "after": [2],
                   "alive": [False, False]}


class _Seen(Exception):
    pass


def test_flutter_solvers_and_qhh_run_on_one_blas_thread(monkeypatch, two_blas_threads):
    """pk_flutter, k_flutter and the Qhh table see one BLAS thread (their first step raises
    after recording the count)."""
    from flutterlab.flutter import gaf, k, pk

    def record(*args, **kwargs):
        raise _Seen(_blas_counts())

    monkeypatch.setattr(pk, "check_solution_inputs", record)
    monkeypatch.setattr(k, "check_solution_inputs", record)
    monkeypatch.setattr(gaf, "phi_kh", record)
    for call in (lambda: pk.pk_flutter(None, None, None, None, 1.0, None),
                 lambda: k.k_flutter(None, None, None, None, 1.0, None),
                 lambda: gaf.generalized_aero_forces(None, np.zeros((1, 1)), [0.5], [0.1])):
        with pytest.raises(_Seen) as info:
            call()
        assert info.value.args[0] == {1}
    assert _blas_counts() == {2}


def _configured(env: dict) -> dict:
    """The environment and counts after configure_process in a fresh interpreter."""
    code = ("import json, os\nimport numpy\nfrom flutterlab import threads\n"
            "threads.configure_process()\nfrom threadpoolctl import threadpool_info\n"
            "print(json.dumps({'env': {v: os.environ.get(v) for v in ('NUMBA_NUM_THREADS', "
            "'OMP_WAIT_POLICY', 'OPENBLAS_NUM_THREADS')}, 'blas': [d['num_threads'] for d in "
            "threadpool_info() if d['user_api'] == 'blas']}))")
    base = {k: v for k, v in os.environ.items() if k not in
            ("NUMBA_NUM_THREADS", "OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "OPENBLAS_NUM_THREADS",
             "OMP_NUM_THREADS", "MKL_NUM_THREADS", threads.THREADS_ENV)}
    out = subprocess.run([sys.executable, "-c", code], env={**base, **env}, capture_output=True,
                         text=True, timeout=120, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_configure_process_sets_defaults_and_respects_the_users():
    doc = _configured({})
    assert doc["env"] == {"NUMBA_NUM_THREADS": str(threads.numba_threads()),
                          "OMP_WAIT_POLICY": "passive", "OPENBLAS_NUM_THREADS": "1"}
    assert set(doc["blas"]) == {1}  # numpy's, loaded before, limited too
    doc = _configured({"NUMBA_NUM_THREADS": "1", "OMP_WAIT_POLICY": "active",
                       "OPENBLAS_NUM_THREADS": "2"})
    assert doc["env"] == {"NUMBA_NUM_THREADS": "1", "OMP_WAIT_POLICY": "active",
                          "OPENBLAS_NUM_THREADS": "2"}
    assert set(doc["blas"]) == {2}
    doc = _configured({threads.THREADS_ENV: "1"})
    assert doc["env"]["NUMBA_NUM_THREADS"] == "1"


def test_a_bad_variable_is_one_error_line():
    env = dict(os.environ, **{threads.THREADS_ENV: "many"})
    out = subprocess.run([sys.executable, "-m", "flutterlab.cli", "--version"], env=env,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    assert out.stderr.strip() == ("flutterlab: error: field FLUTTERLAB_THREADS: the environment "
                                  "variable FLUTTERLAB_THREADS must be a positive integer, got "
                                  "'many'")

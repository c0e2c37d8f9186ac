"""Thread counts that do not fight a busy machine (issue 18).

flutterlab runs on shared workstations and cluster nodes, where other jobs hold cores and a
batch scheduler may give the process fewer CPUs than the machine has.  The policy:

- **Cores**: the CPUs the process may run on (:func:`available_cores`, ``os.sched_getaffinity``:
  ``taskset``, the cpusets of batch schedulers), capped by ``FLUTTERLAB_THREADS`` when set
  (:func:`thread_budget`).
- **Numba** (the DLM / VLM kernels, ``prange`` over receiving boxes): ``min(budget,
  NUMBA_NUM_THREADS)`` threads (:func:`numba_threads`).  Numba's own default pool size is the
  machine's CPU count, affinity ignored; :func:`configure_process` (the ``flutterlab``
  command) sets ``NUMBA_NUM_THREADS`` to the budget before Numba is imported, and
  :func:`parallel_kernels` applies the count (``numba.set_num_threads``, a per-thread setting)
  around the kernels of library calls.  Numba's OpenMP layer (libgomp) lets a thread that
  reaches the end of its share spin for its partner; on a loaded 2-core machine that spinning
  made two threads 1.3x slower than one (and used 1.3x the CPU time).  Unless a wait policy is
  set (``OMP_WAIT_POLICY``, ``GOMP_SPINCOUNT``), ``OMP_WAIT_POLICY=passive`` is set before the
  OpenMP runtime loads (the first Numba-parallel call through :func:`set_numba_threads`, or
  :func:`configure_process`): waiting threads sleep, and two threads were as fast as one there.
- **BLAS** (OpenBLAS under NumPy and SciPy): one thread in the many small dense solves of the
  flutter loop (the LU factorization of each Ajj, the PK / K eigenvalue problems) and inside
  Numba-parallel sections (:func:`single_blas_threads`, through ``threadpoolctl``).  A
  multi-threaded LU of a 228 x 228 matrix synchronizes its threads at every panel; with another
  job on the cores each wait lasts a scheduler time slice, and one factorization took 74 ms
  instead of about 1 ms.  The ``flutterlab`` command runs BLAS on one thread throughout
  unless ``OPENBLAS_NUM_THREADS`` (``OMP_NUM_THREADS``, ``MKL_NUM_THREADS``) is given
  (:func:`configure_process`): its dense work is many small solves, and with a busy process
  beside it a second BLAS thread, spinning between calls, made the whole SOL 145 of the BAH
  wing 6-16 % slower than one thread while Numba-only parallelism lost nothing.  Library
  callers keep their BLAS count outside the blocks above (OpenBLAS: the CPUs of the affinity
  mask).

Environment variables: ``FLUTTERLAB_THREADS`` (a positive integer: at most this many Numba
threads), ``NUMBA_NUM_THREADS`` (Numba's pool size, read when Numba is imported),
``OPENBLAS_NUM_THREADS`` / ``OMP_NUM_THREADS`` / ``MKL_NUM_THREADS`` (the BLAS count, read when
the library loads; given, the command keeps it), ``OMP_WAIT_POLICY`` (``passive`` unless
given).  ``NUMBA_NUM_THREADS=1`` runs the command on one thread.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

from flutterlab.errors import ModelError

__all__ = ["THREADS_ENV", "available_cores", "thread_budget", "numba_threads",
           "set_numba_threads", "single_blas_threads", "parallel_kernels", "configure_process"]

THREADS_ENV = "FLUTTERLAB_THREADS"
_BLAS_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def available_cores() -> int:
    """The number of CPUs this process may run on (its affinity mask; ``os.cpu_count()`` where
    the platform has no ``sched_getaffinity``), at least 1."""
    try:
        n = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        n = os.cpu_count() or 1
    return max(int(n), 1)


def _positive_int(name: str, text: str) -> int:
    try:
        n = int(text.strip())
    except ValueError:
        n = 0
    if n < 1:
        raise ModelError(f"the environment variable {name} must be a positive integer, got "
                         f"{text!r}", field=name)
    return n


def thread_budget() -> int:
    """Threads flutterlab may use: :func:`available_cores`, capped by ``FLUTTERLAB_THREADS``.

    Raises
    ------
    ModelError
        ``FLUTTERLAB_THREADS`` is set to something other than a positive integer.
    """
    n = available_cores()
    env = os.environ.get(THREADS_ENV, "").strip()
    if env:
        n = min(n, _positive_int(THREADS_ENV, env))
    return n


def _numba_pool() -> int:
    """Numba's thread pool size: ``numba.config.NUMBA_NUM_THREADS`` once Numba is imported,
    else what it will read (``NUMBA_NUM_THREADS``, default the machine's CPU count)."""
    numba = sys.modules.get("numba")
    if numba is not None:
        return int(numba.config.NUMBA_NUM_THREADS)
    env = os.environ.get("NUMBA_NUM_THREADS", "").strip()
    if env:
        return _positive_int("NUMBA_NUM_THREADS", env)
    return os.cpu_count() or 1


def numba_threads() -> int:
    """The Numba thread count of the policy: ``min(thread_budget(), NUMBA_NUM_THREADS)``."""
    return max(1, min(thread_budget(), _numba_pool()))


_WAIT_ENV = ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")


def _passive_openmp() -> None:
    """``OMP_WAIT_POLICY=passive`` unless a wait policy is set or Numba's OpenMP pool is up."""
    if "numba.np.ufunc.omppool" not in sys.modules and not any(
            os.environ.get(v, "").strip() for v in _WAIT_ENV):
        os.environ["OMP_WAIT_POLICY"] = "passive"


def set_numba_threads() -> int:
    """Apply :func:`numba_threads` (``numba.set_num_threads``) for the calling thread; returns
    the count.  Imports Numba; before its thread pool starts, sets ``OMP_WAIT_POLICY=passive``
    unless a wait policy is set (module docstring)."""
    _passive_openmp()
    import numba

    n = numba_threads()
    if numba.get_num_threads() != n:
        numba.set_num_threads(n)
    return n


# BLAS limits are process-wide (one OpenBLAS thread count per library): the outermost
# single_blas_threads of any thread sets them, the last one to leave restores them.
_lock = threading.Lock()
_depth = 0
_limits = None
_controller = None
_controller_modules = -1


def _blas_controller():
    """A cached ``threadpoolctl.ThreadpoolController``; rebuilt when modules were imported
    since (a new extension may have loaded another BLAS)."""
    global _controller, _controller_modules
    if _controller is None or _controller_modules != len(sys.modules):
        from threadpoolctl import ThreadpoolController

        _controller = ThreadpoolController()
        _controller_modules = len(sys.modules)
    return _controller


@contextmanager
def single_blas_threads() -> Iterator[None]:
    """Run the block with every loaded BLAS library on one thread (``threadpoolctl``).

    For the many small dense solves of the flutter loop and for Numba-parallel sections;
    nested and concurrent uses (threads) share one limit, restored when the last block
    leaves.  Usable as a decorator (``@single_blas_threads()``).  Libraries first loaded inside
    the block are not limited.
    """
    global _depth, _limits
    with _lock:
        if _depth == 0:
            blas = _blas_controller().select(user_api="blas").lib_controllers
            _limits = [(lib, lib.num_threads) for lib in blas]
            for lib, _ in _limits:
                lib.set_num_threads(1)
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                limits, _limits = _limits, None
                for lib, n in limits:
                    # set again while the library reports another count: OpenBLAS, restored
                    # from a thread other than the one that limited it, was seen under load to
                    # keep one thread (rarely, in the test suite's subprocess); past three
                    # tries, yield the CPU between tries (up to ~50 ms in all)
                    for attempt in range(50):
                        lib.set_num_threads(n)
                        if lib.num_threads == n:
                            break
                        if attempt >= 2:
                            time.sleep(1e-3)


@contextmanager
def parallel_kernels() -> Iterator[int]:
    """A Numba-parallel section: :func:`set_numba_threads` and :func:`single_blas_threads`;
    yields the Numba thread count."""
    n = set_numba_threads()
    with single_blas_threads():
        yield n


def configure_process() -> None:
    """Thread defaults for a ``flutterlab`` command process, before Numba is imported.

    Sets ``NUMBA_NUM_THREADS`` to :func:`numba_threads` unless it is set (Numba would size its
    pool by the machine's CPUs, ignoring the affinity mask), ``OMP_WAIT_POLICY=passive`` unless a
    wait policy is set, and BLAS to one thread unless a BLAS variable is set (the libraries
    loaded already through ``threadpoolctl``, the later ones through
    ``OPENBLAS_NUM_THREADS=1``).  The variables reach the processes it starts (Dask workers).
    Library code does not call it: it changes the process environment.
    """
    if "numba" not in sys.modules and not os.environ.get("NUMBA_NUM_THREADS", "").strip():
        os.environ["NUMBA_NUM_THREADS"] = str(numba_threads())
    _passive_openmp()
    if not any(os.environ.get(v, "").strip() for v in _BLAS_ENV):
        os.environ["OPENBLAS_NUM_THREADS"] = "1"
        if "numpy" in sys.modules or "scipy" in sys.modules:
            from threadpoolctl import threadpool_limits

            threadpool_limits(limits=1, user_api="blas")

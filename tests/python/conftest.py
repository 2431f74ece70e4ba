# The Python module's tests, run by ctest (tests/CMakeLists.txt) with PYTHONPATH set to the
# build tree's python/ folder, TVMMP_BIN to its apps/ folder and TVMMP_SOURCE to the sources.
import os
import pathlib
import threading
import time

import pytest

SOURCE = pathlib.Path(os.environ.get("TVMMP_SOURCE", pathlib.Path(__file__).resolve().parents[2]))
BIN = pathlib.Path(os.environ.get("TVMMP_BIN", SOURCE / "build" / "apps"))


@pytest.fixture
def source():
    return SOURCE


@pytest.fixture
def bin_dir():
    return BIN


def serial_and_parallel(work):
    """Seconds for work() twice in a row and twice in two threads (after one warm-up call), and
    the results of the two threaded calls."""
    work()
    t0 = time.perf_counter()
    work()
    work()
    serial = time.perf_counter() - t0
    results = []
    threads = [threading.Thread(target=lambda: results.append(work())) for _ in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return serial, time.perf_counter() - t0, results

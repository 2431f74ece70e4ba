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


def longest_pause_during(work):
    """work() in another thread while this one keeps running Python: (the call's seconds, the
    longest this thread went without running meanwhile, the call's result). A call that holds
    the GIL stops this thread for about its whole length; one that releases it, for no longer
    than the scheduler takes, however loaded the machine is."""
    go, finished, out = threading.Event(), threading.Event(), {}

    def run():
        go.wait()
        t0 = time.perf_counter()
        try:
            out["result"] = work()
        except BaseException as e:  # raised again in the caller's thread, below
            out["error"] = e
        finally:
            out["seconds"] = time.perf_counter() - t0
            finished.set()

    thread = threading.Thread(target=run)
    thread.start()
    last, pause = time.perf_counter(), 0.0
    go.set()  # this thread is running: the call starts now
    while True:
        now = time.perf_counter()
        pause, last = max(pause, now - last), now
        if finished.is_set():
            break
    thread.join()
    if "error" in out:
        raise out["error"]
    return out["seconds"], pause, out["result"]

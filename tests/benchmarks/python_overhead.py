#!/usr/bin/env python3
"""The Python call overhead of tvmmp.MeasureWorkspace on a warm workspace, against the C++
benchmark BM_MeasureWarmInstance (the same call on the paper's Case 2 instance, 16 joints, 4 LPs).

    PYTHONPATH=build/python python3 tests/benchmarks/python_overhead.py build/tests/benchmarks/measure_benchmark

Prints the C++ time per evaluation, the Python time per call (ws.tvmmp and ws.evaluate) and the
overhead as a share of the C++ time (with forces=True the binding LP is solved once more: work,
not overhead)."""
import json
import pathlib
import subprocess
import sys
import timeit

import tvmmp

bench = sys.argv[1] if len(sys.argv) > 1 else "build/tests/benchmarks/measure_benchmark"


def cpp_us():
    """The fastest of 5 repetitions of the C++ benchmark [us] (the machine's speed varies: the
    C++ and Python timings are interleaved and the fastest of each is kept)."""
    out = subprocess.run([bench, "--benchmark_filter=BM_MeasureWarmInstance$", "--benchmark_format=json",
                          "--benchmark_repetitions=5"], check=True, capture_output=True, text=True).stdout
    return min(b["real_time"] for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration")


source = pathlib.Path(__file__).resolve().parents[2]
s = tvmmp.load_instance(str(source / "configs" / "instances" / "paper_case2_s.yaml"))
ws = tvmmp.MeasureWorkspace()
ws.tvmmp(s)
n = 2000
calls = (("ws.tvmmp(s)", lambda: ws.tvmmp(s)), ("ws.evaluate(s)", lambda: ws.evaluate(s)),
         ("+ forces=True", lambda: ws.evaluate(s, forces=True)))
best_cpp, best_py = float("inf"), {name: float("inf") for name, _ in calls}
for _ in range(3):
    best_cpp = min(best_cpp, cpp_us())
    for name, call in calls:
        best_py[name] = min(best_py[name], min(timeit.repeat(call, number=n, repeat=3)) / n * 1e6)
for name, _ in calls:
    py_us = best_py[name]
    print(f"{name:16s} {py_us:8.2f} us per call; C++ BM_MeasureWarmInstance {best_cpp:8.2f} us; "
          f"overhead {py_us - best_cpp:6.2f} us = {100 * (py_us - best_cpp) / best_cpp:5.1f} %")

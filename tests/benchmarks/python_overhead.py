#!/usr/bin/env python3
"""The Python call overhead of tvmmp.MeasureWorkspace on a warm workspace, against the C++
benchmark BM_MeasureWarm/0/0 (the paper's Case 2 grasp, 16 joints, 4 LPs).

    PYTHONPATH=build/python python3 tests/benchmarks/python_overhead.py build/tests/benchmarks/measure_benchmark

Prints the C++ time per evaluation, the Python time per call (ws.tvmmp and ws.evaluate) and the
overhead as a share of the C++ time."""
import json
import pathlib
import subprocess
import sys
import timeit

import tvmmp

bench = sys.argv[1] if len(sys.argv) > 1 else "build/tests/benchmarks/measure_benchmark"
out = subprocess.run([bench, "--benchmark_filter=BM_MeasureWarm/0/0$", "--benchmark_format=json",
                      "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true"],
                     check=True, capture_output=True, text=True).stdout
cpp_us = next(b["real_time"] for b in json.loads(out)["benchmarks"] if b["aggregate_name"] == "median")
source = pathlib.Path(__file__).resolve().parents[2]
s = tvmmp.load_instance(str(source / "configs" / "instances" / "paper_case2_s.yaml"))
ws = tvmmp.MeasureWorkspace()
ws.tvmmp(s)
n = 2000
for name, call in (("ws.tvmmp(s)", lambda: ws.tvmmp(s)), ("ws.evaluate(s)", lambda: ws.evaluate(s))):
    py_us = min(timeit.repeat(call, number=n, repeat=5)) / n * 1e6
    print(f"{name:16s} {py_us:8.2f} us per call; C++ BM_MeasureWarm/0/0 {cpp_us:8.2f} us; "
          f"overhead {py_us - cpp_us:6.2f} us = {100 * (py_us - cpp_us) / cpp_us:5.1f} %")

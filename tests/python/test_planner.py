# tvmmp.plan_grasp / evaluate_grasp against plan-grasp's JSON, their errors, and the GIL.
import json
import subprocess
import threading

import numpy as np
import pytest

import tvmmp
from conftest import BIN, longest_pause_during


def without_timings(node):
    """The JSON without what differs between two runs of the same plan: timings."""
    if isinstance(node, dict):
        return {k: without_timings(v) for k, v in node.items() if k not in ("timings",)}
    if isinstance(node, list):
        return [without_timings(x) for x in node]
    return node


def as_json_values(node):
    """A plan_grasp() result back in JSON's types (arrays to lists, derived keys dropped)."""
    if isinstance(node, dict):
        if set(node) == {"position", "quaternion_xyzw", "matrix"}:
            node = {"position": node["position"], "quaternion_xyzw": node["quaternion_xyzw"]}
        return {k: as_json_values(v) for k, v in node.items()
                if not (k == "q" and "joint_angles" in node) and not (k == "squeeze_q" and "squeeze_joint_angles" in node)}
    if isinstance(node, np.ndarray):
        return node.tolist()
    if isinstance(node, list):
        return [as_json_values(x) for x in node]
    return node


def test_plan_grasp_equals_the_cli_for_the_default_run(tmp_path):
    out = tmp_path / "r.json"
    subprocess.run([str(BIN / "plan-grasp"), "--seed", "1", "--out", str(out)], check=True, capture_output=True)
    cli = without_timings(json.loads(out.read_text()))
    py = tvmmp.plan_grasp(seed=1)  # the CLI's defaults: the ball mesh, lift, paper_hand
    assert py["status"] == "ok"
    assert isinstance(py["q"], np.ndarray) and py["q"].shape == (16,)
    assert py["wrist_pose"]["matrix"].shape == (4, 4)
    assert py["approach_path"].shape[1] == 16
    # What a position-controlled hand executes, as arrays in the hand's order.
    assert np.array_equal(py["pregrasp"]["q"], py["approach_path"][0]) and np.array_equal(py["grasp"]["q"], py["q"])
    k = np.array(list(py["servo_stiffness"].values()))
    tau = k * (py["squeeze"]["q"] - py["q"])
    assert np.abs(tau).max() > 0.01 and all(w["squeeze_q"].shape == (16,) for w in py["trajectory"])
    assert [c["stiffness_scale"] for c in py["servo_scales"]] == [0.5, 2]
    assert all(c["holds"] and 0 < c["displacement"] < 0.05 for c in py["servo_scales"])
    assert as_json_values(without_timings(py)) == cli
    # The planned grasp, evaluated: the same minimum TVMMP along the lift.
    contacts = np.array([c["position"] for c in py["contacts"] if c["finger"] is not None])
    e = tvmmp.evaluate_grasp(py["q"], contacts, base=py["wrist_pose"]["matrix"])
    assert e["status"] == "ok", e["reason"]
    assert e["min_tvmmp"] == pytest.approx(py["min_tvmmp"], rel=1e-3)


def test_bad_input_raises_value_error_and_no_grasp_is_a_status():
    with pytest.raises(ValueError, match="unknown task 'juggle'"):
        tvmmp.plan_grasp(task="juggle")
    with pytest.raises(ValueError, match="unknown option 'max_candidate'"):
        tvmmp.plan_grasp(max_candidate=10)
    with pytest.raises(ValueError, match="max_candidates"):
        tvmmp.plan_grasp(max_candidates=-1)
    with pytest.raises(ValueError, match="expected an integer"):
        tvmmp.plan_grasp(max_candidates=0.5)
    with pytest.raises(ValueError, match="whole_candidates"):
        tvmmp.plan_grasp(whole_candidates=-1)
    with pytest.raises(ValueError, match="seed"):
        tvmmp.plan_grasp(seed=-1)
    with pytest.raises(ValueError, match="contacts"):
        tvmmp.evaluate_grasp(np.zeros(16), np.zeros((4, 2)))
    # A task the hand cannot do within its budget: a result, not an exception.
    r = tvmmp.plan_grasp(max_candidates=1, threads=1, seed=2)
    assert r["status"] in ("ok", "no_grasp")
    if r["status"] == "no_grasp":
        assert r["reason"]


def test_planning_releases_the_gil():
    options = dict(max_candidates=100, threads=1, seed=1, refine_evaluations=0, library_iterations=0,
                   local_search_starts=0)
    a = tvmmp.plan_grasp(**options)
    seconds, pause, r = longest_pause_during(lambda: tvmmp.plan_grasp(**options))
    print(f"a plan of {seconds:.2f} s; the calling thread's longest pause meanwhile {pause:.3f} s")
    assert r["min_tvmmp"] == a["min_tvmmp"]  # seeded: the same plan from another thread
    assert seconds > 0.2  # long enough to tell
    assert pause < 0.5 * seconds  # a held GIL: the whole call
    # Two plans at once, in two threads: each the same seeded plan.
    results = []
    threads = [threading.Thread(target=lambda: results.append(tvmmp.plan_grasp(**options))) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert [r["min_tvmmp"] for r in results] == [a["min_tvmmp"]] * 2

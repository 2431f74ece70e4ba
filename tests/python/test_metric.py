# tvmmp.measure / polytope / GraspSystem / Hand against the command line and against themselves.
import json
import subprocess

import numpy as np
import pytest

import tvmmp
from conftest import BIN, SOURCE, longest_pause_during


def cli_json(*args):
    out = subprocess.run([str(BIN / "tvmmp"), *args], check=True, capture_output=True, text=True).stdout
    return [json.loads(line) for line in out.splitlines() if line.strip()]


def random_system(rng, fingers=3, joints=3, planar=False):
    """A random spatial grasp of a ball (like the C++ tests' RandomSpatialGrasp), from arrays."""
    d = 2 if planar else 3
    D = 3 if planar else 6
    M = fingers * joints
    origin = np.array([0.1, 0.0, 0.1])[:d] + 0.02 * rng.standard_normal(d)
    positions, normals, jacobians = [], [], []
    for f in range(fingers):
        az = 2 * np.pi * (f + 0.3 * rng.uniform(-1, 1)) / fingers
        el = 0.0 if planar else 0.5 * rng.uniform(-1, 1)
        u = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])[:d]
        u /= np.linalg.norm(u)
        positions.append(origin + 0.05 * u)
        normals.append(-u)
        J = np.zeros((d, M))
        J[:, f * joints:(f + 1) * joints] = 0.1 * rng.uniform(-1, 1, (d, joints))
        jacobians.append(J)
    refs = np.zeros((1, D))
    refs[0, 1 if planar else 2] = -1.0
    rvds = rng.uniform(-1, 1, (4, D))
    rvds[:, d:] *= 0.2
    return tvmmp.GraspSystem(
        positions=np.array(positions), normals=np.array(normals), jacobians=jacobians, states=["F"] * fingers,
        mu=0.5, ranges=[np.array([[0, 0], [1.052, 0], [1.052, 22.25], [0, 25.03]])],
        gravity_torques=0.05 * rng.uniform(-1, 1, M), refs=refs, rvds=rvds, object_origin=origin)


def same_measure(py, cli):
    assert py["status"] == cli["status"]
    if cli["status"] in ("optimal", "unbounded"):
        assert py["tvmmp"] == pytest.approx(cli["tvmmp"], rel=1e-12, abs=1e-12)
        assert [list(p) for p in py["pairs"]] == [[p["refs"], p["rvds"]] for p in cli["pairs"]]
        assert py["alphas"] == pytest.approx([p["alpha"] for p in cli["pairs"]], rel=1e-12, abs=1e-12)
        assert py["distribution"] == pytest.approx(np.array(cli["distribution"]), rel=1e-12, abs=1e-12)
    if cli["status"] == "optimal":
        assert (py["binding_refs"], py["binding_rvds"]) == (cli["binding"]["refs"], cli["binding"]["rvds"])
        assert py.binding == (cli["binding"]["refs"], cli["binding"]["rvds"])


def test_measure_equals_the_cli_on_every_shipped_instance():
    files = sorted((SOURCE / "configs" / "instances").glob("*.yaml"))
    assert files
    for f, cli in zip(files, cli_json("measure", "--json", *map(str, files))):
        same_measure(tvmmp.measure(tvmmp.load_instance(str(f))), cli)


def test_measure_equals_the_cli_on_50_generated_instances(tmp_path):
    rng = np.random.default_rng(20261216)
    systems, files = [], []
    for n in range(50):
        s = random_system(rng, fingers=3 + n % 2, planar=(n % 5 == 4))
        f = tmp_path / f"g{n}.yaml"
        s.save(str(f))
        systems.append(s)
        files.append(str(f))
    statuses = set()
    for s, cli in zip(systems, cli_json("measure", "--json", *files)):
        same_measure(tvmmp.measure(s), cli)
        statuses.add(cli["status"])
    assert "optimal" in statuses


def test_robust_variant_and_workspace_agree_with_measure():
    rng = np.random.default_rng(3)
    ws = tvmmp.MeasureWorkspace()
    for _ in range(10):
        s = random_system(rng, fingers=4)
        cold = tvmmp.measure(s)
        warm = ws.evaluate(s)
        assert warm["status"] == cold["status"]
        if cold["status"] == "optimal":
            assert warm["tvmmp"] == pytest.approx(cold["tvmmp"], rel=1e-9)
            assert ws.tvmmp(s) == pytest.approx(cold["tvmmp"], rel=1e-9)
            assert tvmmp.measure(s, robust=True)["tvmmp"] <= cold["tvmmp"] * (1 + 1e-9)


def test_polytope_equals_the_cli():
    f = str(SOURCE / "configs" / "instances" / "paper_case2_s.yaml")
    cli = json.loads(subprocess.run([str(BIN / "tvmmp"), "polytope", "--json", "--tolerance", "1e-3", f],
                                    check=True, capture_output=True, text=True).stdout)
    py = tvmmp.polytope(tvmmp.load_instance(f), tolerance=1e-3)
    assert py["status"] == cli["status"] == "ok"
    assert py["affine_dimension"] == cli["affine_dimension"]
    assert py["vertices"].shape == (len(cli["vertices"]), 6)
    assert py["facet_normals"].shape[0] == len(cli["facets"])
    assert [f["offset"] for f in py.facets] == pytest.approx([f["offset"] for f in cli["facets"]], rel=1e-9)
    assert py["volume"] == pytest.approx(cli["volume"], rel=1e-9)
    assert py["basis"] == pytest.approx(np.array(cli["basis"]), abs=1e-12)
    # Every vertex satisfies every facet (within the absolute tolerance).
    y = (py["vertices"] - py["origin"]) @ py["basis"].T
    assert np.all(y @ py["facet_normals"].T <= py["facet_offsets"] + 2 * py["tolerance"])


def test_bad_input_raises_value_error_with_the_message():
    good = dict(positions=np.array([[0.05, 0, 0.1], [-0.05, 0, 0.1]]), normals=np.array([[-1.0, 0, 0], [1.0, 0, 0]]),
                jacobians=[np.eye(3, 6), np.eye(3, 6, 3)], states=["F", "F"], mu=0.5,
                ranges=[np.array([[0, 0], [1.0, 0], [1.0, 20.0], [0, 25.0]])], refs=np.array([[0, 0, -1.0, 0, 0, 0]]),
                rvds=np.array([[0, 0, 1.0, 0, 0, 0]]), object_origin=np.array([0, 0, 0.1]))
    tvmmp.GraspSystem(**good)
    cases = [
        (dict(normals=np.array([[-2.0, 0, 0], [1.0, 0, 0]])), "normal"),
        (dict(normals=np.array([[np.nan, 0, 0], [1.0, 0, 0]])), "normal"),
        (dict(states=["F", "X"]), "'X' is not one of F, N, S, D"),
        (dict(jacobians=[np.eye(3, 5), np.eye(3, 6, 3)]), "jacobian"),
        (dict(jacobians=[np.eye(3, 6)]), "jacobians: expected 2"),
        (dict(ranges=[np.array([[0, 0], [1.0, 5.0], [0.2, 0.2], [0, 25.0]])]), "ranges[0]"),
        (dict(refs=np.array([[0, 0, -1.0, 0, 0]])), "refs: expected 6 columns"),
    ]
    for change, text in cases:
        with pytest.raises(ValueError) as e:
            tvmmp.GraspSystem(**{**good, **change})
        assert text in str(e.value), (change, str(e.value))
        assert "\n" not in str(e.value)
    with pytest.raises(ValueError, match="cannot open"):
        tvmmp.load_instance("/nonexistent/grasp.yaml")
    with pytest.raises(ValueError, match="non-zero RVDS"):
        tvmmp.measure(tvmmp.GraspSystem(**{**good, "rvds": np.zeros((1, 6))}))


def test_hand_jacobian_is_the_derivative_of_fk():
    hand = tvmmp.Hand.load(str(SOURCE / "configs" / "hands" / "paper_hand.yaml"))
    q = 0.5 * (hand.lower + hand.upper)
    link = hand.link_names[-1]
    k = hand.link_names.index(link)
    point = np.array([0.01, 0.0, 0.02])
    J = hand.jacobian(q, link, point)
    assert J.shape == (6, hand.num_dofs)
    h = 1e-6
    for i in range(hand.num_dofs):
        dq = np.zeros(hand.num_dofs)
        dq[i] = h
        Tp, Tm = hand.fk(q + dq)[k], hand.fk(q - dq)[k]
        v = (Tp[:3, :3] @ point + Tp[:3, 3] - Tm[:3, :3] @ point - Tm[:3, 3]) / (2 * h)
        assert J[:3, i] == pytest.approx(v, abs=1e-7)
    assert hand.gravity_torques(q).shape == (hand.num_dofs,)
    with pytest.raises(ValueError):
        hand.fk(np.zeros(3))
    with pytest.raises(ValueError, match="no link"):
        hand.jacobian(q, "no_such_link")


def test_long_calls_release_the_gil():
    # One long call (the GIL is taken again between calls, so several short ones cannot tell).
    s = tvmmp.load_instance(str(SOURCE / "configs" / "instances" / "elongated_6d.yaml"))
    seconds, pause, _ = longest_pause_during(lambda: tvmmp.polytope(s, tolerance=1e-4))
    print(f"a polytope of {seconds:.3f} s; the calling thread's longest pause meanwhile {pause:.3f} s")
    assert seconds > 0.2  # long enough to tell
    assert pause < 0.5 * seconds  # a held GIL: the whole call


def test_forces_hold_the_load_and_results_have_attributes():
    rng = np.random.default_rng(8)
    checked = 0
    for _ in range(10):
        s = random_system(rng, fingers=4)
        r = tvmmp.measure(s)
        assert r.status == r["status"]
        if r.status != "optimal":
            assert r.forces.shape == (0, 3)
            continue
        assert r.forces.shape == (4, 3)
        origin = np.array(s.to_yaml().split("object_origin: [")[1].split("]")[0].split(","), dtype=float)
        w = s.refs[r.binding_refs].copy()
        for p, f in zip(s.positions, r.forces):
            w[:3] += f
            w[3:] += np.cross(p - origin, f)
        assert np.abs(w).max() < 1e-9  # eq. (19): sum_i G_i f_i = -w_k
        checked += 1
    assert checked >= 5
    with pytest.raises(AttributeError):
        tvmmp.measure(s).no_such_key


def test_systems_and_results_cross_process_pools():
    """Systems pickle (as their instance text) and results are plain data: a process pool works."""
    import concurrent.futures
    import pickle

    rng = np.random.default_rng(5)
    systems = [random_system(rng, fingers=4) for _ in range(4)]
    again = pickle.loads(pickle.dumps(systems[0]))
    assert tvmmp.measure(again)["tvmmp"] == pytest.approx(tvmmp.measure(systems[0])["tvmmp"], rel=1e-12, nan_ok=True)
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        remote = list(pool.map(tvmmp.measure, systems))
    for s, r in zip(systems, remote):
        assert r["status"] == tvmmp.measure(s)["status"]
        assert r["tvmmp"] == pytest.approx(tvmmp.measure(s)["tvmmp"], rel=1e-12, nan_ok=True)

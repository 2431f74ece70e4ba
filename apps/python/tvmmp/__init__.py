"""TVMMP: joint torque-velocity pair based manipulability of grasps (Watanabe, IROS 2008).

The measure and the velocity polytope of a grasp system, hand kinematics, and the grasp planner,
from Python. Units are SI (m, N, N m, rad/s, s); frames are the world's (z up) unless a docstring
says otherwise. Bad input raises ValueError with a one-line message naming the value (and the
file); expected outcomes are values: a measure's "status", a plan's "status" ("ok"/"no_grasp").
Long calls release the GIL, so threads run them in parallel.

    import tvmmp
    s = tvmmp.load_instance("configs/instances/paper_case2_s.yaml")
    r = tvmmp.measure(s)            # r["status"], r["tvmmp"], r["alphas"], ...
    p = tvmmp.polytope(s)           # p["vertices"], p["volume"], ...
    g = tvmmp.plan_grasp(object="ball", task="lift", hand="paper_hand", seed=1)
"""
import json as _json
import os as _os

import numpy as _np

from ._tvmmp import (  # noqa: F401
    GraspSystem,
    Hand,
    load_instance,
)
from . import _tvmmp


class Result(dict):
    """A result: a dict whose keys are also attributes (r["tvmmp"] or r.tvmmp)."""

    def __getattr__(self, key):
        try:
            return self[key]
        except KeyError:
            raise AttributeError(key) from None

    def __dir__(self):
        return list(self.keys()) + list(super().__dir__())


def _measure_result(d):
    r = Result(d)
    r["binding"] = (r["binding_refs"], r["binding_rvds"]) if r["binding_rvds"] >= 0 else None
    return r


def measure(system, robust=False, exact=False, forces=True):
    return _measure_result(_tvmmp.measure(system, robust=robust, exact=exact, forces=forces))


measure.__doc__ = _tvmmp.measure.__doc__


def polytope(system, tolerance=1e-4, volume=True, rounded=False):
    r = Result(_tvmmp.polytope(system, tolerance=tolerance, volume=volume, rounded=rounded))
    # As tvmmp polytope --json: facets [{"normal", "offset"}] beside the arrays.
    r["facets"] = [{"normal": n, "offset": float(o)} for n, o in zip(r["facet_normals"], r["facet_offsets"])]
    return r


polytope.__doc__ = _tvmmp.polytope.__doc__


class MeasureWorkspace(_tvmmp.MeasureWorkspace):
    __doc__ = _tvmmp.MeasureWorkspace.__doc__

    def evaluate(self, system, robust=False, exact=False, forces=False):
        return _measure_result(super().evaluate(system, robust=robust, exact=exact, forces=forces))

    evaluate.__doc__ = _tvmmp.MeasureWorkspace.evaluate.__doc__


def _data_dir():
    """configs/ and meshes/: $TVMMP_DATA_DIR when set; for the installed package
    <prefix>/share/tvmmp; in the build tree (or when that is missing) the source tree."""
    env = _os.environ.get("TVMMP_DATA_DIR")
    if env:
        return env
    here = _os.path.realpath(_os.path.dirname(__file__))
    if not here.startswith(_os.path.realpath(_tvmmp.BUILD_DIR) + _os.sep):
        # Installed: <prefix>/lib/python3.X/dist-packages/tvmmp -> <prefix>/share/tvmmp.
        for share in (_os.path.join(here, *[_os.pardir] * 4, "share", "tvmmp"), _tvmmp.INSTALL_DATA_DIR):
            if _os.path.isdir(_os.path.join(share, "configs")):
                return _os.path.realpath(share)
    return _tvmmp.SOURCE_DATA_DIR


DATA_DIR = _data_dir()

__all__ = ["GraspSystem", "Hand", "MeasureWorkspace", "Result", "load_instance", "measure", "polytope",
           "plan_grasp", "evaluate_grasp", "DATA_DIR"]

_POSE_KEYS = ("object_pose", "wrist_pose")


def _arrays(node, hand_dofs=None):
    """The planner's JSON with NumPy arrays: poses get 'position' (3,), 'quaternion_xyzw' (4,)
    and 'matrix' (4, 4); every 'joint_angles' {name: value} gets a sibling 'q' (M,) in the
    hand's order (a waypoint's 'squeeze_joint_angles' a sibling 'squeeze_q'); number lists
    become arrays."""
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            if isinstance(v, dict) and set(v) == {"position", "quaternion_xyzw"}:
                out[k] = _pose(v)
            elif k == "joint_angles" and isinstance(v, dict):
                out[k] = v
                out["q"] = _np.array(list(v.values()), dtype=float)
            elif k == "squeeze_joint_angles" and isinstance(v, dict):
                out[k] = v
                out["squeeze_q"] = _np.array(list(v.values()), dtype=float)
            elif k == "approach_wrist" and isinstance(v, list):
                out[k] = [_pose(p) for p in v]
            else:
                out[k] = _arrays(v)
        return out
    if isinstance(node, list):
        if node and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in node):
            return _np.array(node, dtype=float)
        if node and all(isinstance(x, list) and x and all(isinstance(y, (int, float)) for y in x) for x in node):
            return _np.array(node, dtype=float)
        return [_arrays(x) for x in node]
    return node


def _pose(p):
    x, y, z, w = p["quaternion_xyzw"]
    R = _np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                   [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                   [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    M = _np.eye(4)
    M[:3, :3] = R
    M[:3, 3] = p["position"]
    return {"position": _np.array(p["position"], dtype=float),
            "quaternion_xyzw": _np.array(p["quaternion_xyzw"], dtype=float), "matrix": M}


def plan_grasp(object=None, task="lift", hand="paper_hand", seed=1, data_dir=None, **options):
    """plan_grasp(object=None, task="lift", hand="paper_hand", seed=1, data_dir=None, **options) -> dict

    Plans a grasp as `plan-grasp` does and returns the content of its JSON (planner/README.md, "Output")
    as Python objects: "status" ("ok" or "no_grasp", with "reason"), "tvmmp" and "min_tvmmp"
    [m/s or rad/s], "profile", "trajectory", "joint_angles" ({name: rad}) with "q" (M,) beside it,
    "wrist_pose"/"object_pose" ({"position" (3,) m, "quaternion_xyzw" (4,), "matrix" (4, 4)}),
    "contacts" (position, normal in the world, holding_force [N]), "approach_path" (n, M),
    "pregrasp", "grasp" and "squeeze" (each {"joint_angles", "q", "wrist_pose" for a free hand}:
    what a position-controlled hand executes; every trajectory waypoint has its "squeeze_q"),
    "servo_stiffness" ({name: N m/rad}, what the squeeze targets assume), "servo_scales" (what
    the targets do with servos 0.5 and 2 times as stiff: "holds", "displacement" [m],
    "rotation" [rad]), "alternatives",
    "candidates", "refinement", "timings" [s], "notes".

    object, task, hand: a name from data_dir/configs/{objects,tasks,hands} or a file path (an
    object may be a mesh; default the CLI's, meshes/ball.obj with its config). options (the
    CLI's, as keywords): time_limit [s], threads, max_candidates, whole_candidates,
    rescue_candidates, profile_candidates, local_search_starts (search.ascent_starts),
    library_target (search.library_target), refine_evaluations, refine_starts, ascent_steps,
    num_grasps, approach_iterations, library_iterations, friction_safety, sharp_edge_margin [m],
    link_clearance [m]. Raises ValueError for bad input or options; a plan that finds nothing is
    status "no_grasp", not an exception. Releases the GIL while planning.
    """
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"plan_grasp: seed {seed!r}: expected a non-negative integer")
    data = data_dir or DATA_DIR
    text = _tvmmp._plan_grasp_json(str(object or _os.path.join(data, "meshes", "ball.obj")), str(task), str(hand), seed,
                                   data, options)
    return Result(_arrays(_json.loads(text)))


def evaluate_grasp(q, contacts, object=None, task="lift", hand="paper_hand", base=None, data_dir=None, **options):
    """evaluate_grasp(q, contacts, object=None, task="lift", hand="paper_hand", base=None, data_dir=None, **options) -> dict

    Scores a grasp you have, as the planner scores its candidates: the hand at joint angles q
    (M,) [rad or m, the hand's order], its base at `base` (4 x 4, world; ignored for a fixed
    hand), one fingertip contact point per finger in `contacts` (F, 3) [m, world, the object at
    the task's start pose]. Returns the same dict as plan_grasp() (status "ok" with tvmmp,
    min_tvmmp, profile; or "no_grasp" with the reason). Raises ValueError for bad input.
    """
    q = _np.asarray(q, dtype=float)
    contacts = _np.atleast_2d(_np.asarray(contacts, dtype=float))
    data = data_dir or DATA_DIR
    text = _tvmmp._evaluate_grasp_json(str(object or _os.path.join(data, "meshes", "ball.obj")), str(task), str(hand), q,
                                       base, contacts, data, options)
    return Result(_arrays(_json.loads(text)))

// The `tvmmp` Python module's native part (`tvmmp._tvmmp`): grasp systems from NumPy arrays or
// instance files, the measure and the polytope, hands (kinematics, Jacobians, gravity torques),
// and the planner. Errors of bad input raise ValueError with the library's one-line message;
// expected outcomes (infeasible, unbounded, no grasp) are statuses. Every long call releases the
// GIL. The Python package (`tvmmp/__init__.py`) turns the planner's JSON into Python objects.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "plan_grasp_run.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/metric/measure.h"
#include "tvmmp/metric/polytope.h"
#include "tvmmp/planner/planner.h"

namespace py = pybind11;

namespace tvmmp::python {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Rows of a (n x k) array as vectors, checking k.
std::vector<VectorXd> Rows(const RowMatrix& m, int k, const std::string& what) {
  if (m.rows() > 0 && m.cols() != k) {
    throw Error("GraspSystem: " + what + ": expected " + std::to_string(k) + " columns, got " +
                std::to_string(m.cols()));
  }
  std::vector<VectorXd> out;
  for (int i = 0; i < m.rows(); ++i) out.push_back(m.row(i).transpose());
  return out;
}

RowMatrix Stack(const std::vector<VectorXd>& v, int cols) {
  RowMatrix m(static_cast<int>(v.size()), cols);
  for (size_t i = 0; i < v.size(); ++i) m.row(static_cast<int>(i)) = v[i].transpose();
  return m;
}

ContactState ParseState(const std::string& s, int i) {
  if (s == "F") return ContactState::kF;
  if (s == "N") return ContactState::kN;
  if (s == "S") return ContactState::kS;
  if (s == "D") return ContactState::kD;
  throw Error("GraspSystem: contacts[" + std::to_string(i) + "].state: '" + s + "' is not one of F, N, S, D");
}

// A GraspSystem from arrays; Finalize() checks it with the loader's messages.
GraspSystem MakeSystem(const RowMatrix& positions, const RowMatrix& normals, const std::vector<RowMatrix>& jacobians,
                       const std::vector<std::string>& states, const py::object& mu,
                       const std::vector<RowMatrix>& ranges, const std::vector<int>& joint_ranges,
                       const py::object& gravity_torques, const RowMatrix& refs, const RowMatrix& rvds,
                       const py::object& object_origin, const py::object& names, const py::object& slips,
                       const py::object& environment, int friction_cone_sides, const std::string& friction_cone,
                       const py::object& rvds_cone) {
  GraspSystem s;
  const int nc = static_cast<int>(positions.rows());
  const int d = static_cast<int>(positions.cols());
  if (d != 2 && d != 3)
    throw Error("GraspSystem: positions: expected 2 or 3 columns (planar or spatial), got " + std::to_string(d));
  s.dimension = d;
  const int D = s.twist_dim();
  if (normals.rows() != nc || normals.cols() != d) {
    throw Error("GraspSystem: normals: expected " + std::to_string(nc) + " x " + std::to_string(d) + ", got " +
                std::to_string(normals.rows()) + " x " + std::to_string(normals.cols()));
  }
  if (static_cast<int>(jacobians.size()) != nc) {
    throw Error("GraspSystem: jacobians: expected " + std::to_string(nc) + " matrices (one per contact), got " +
                std::to_string(jacobians.size()));
  }
  if (static_cast<int>(states.size()) != nc) {
    throw Error("GraspSystem: states: expected " + std::to_string(nc) + " states, got " +
                std::to_string(states.size()));
  }
  const int M = nc > 0 ? static_cast<int>(jacobians[0].cols()) : 0;
  std::vector<double> mus(nc, 0.0);
  if (py::isinstance<py::float_>(mu) || py::isinstance<py::int_>(mu)) {
    mus.assign(nc, mu.cast<double>());
  } else {
    mus = mu.cast<std::vector<double>>();
    if (static_cast<int>(mus.size()) != nc)
      throw Error("GraspSystem: mu: expected one number or " + std::to_string(nc) + ", got " +
                  std::to_string(mus.size()));
  }
  std::vector<std::string> contact_names;
  if (!names.is_none()) contact_names = names.cast<std::vector<std::string>>();
  std::vector<bool> env(nc, false);
  if (!environment.is_none()) env = environment.cast<std::vector<bool>>();
  if (static_cast<int>(env.size()) != nc)
    throw Error("GraspSystem: environment: expected " + std::to_string(nc) + " flags");
  std::vector<py::object> slip(nc, py::none());
  if (!slips.is_none()) slip = slips.cast<std::vector<py::object>>();
  if (static_cast<int>(slip.size()) != nc)
    throw Error("GraspSystem: slips: expected " + std::to_string(nc) + " entries (None where not S)");
  for (int i = 0; i < nc; ++i) {
    Contact c;
    c.name = contact_names.empty() ? "c" + std::to_string(i) : contact_names.at(i);
    c.state = ParseState(states[i], i);
    c.position = positions.row(i).transpose();
    c.normal = normals.row(i).transpose();
    c.mu = mus[i];
    c.environment = env[i];
    c.jacobian = jacobians[i];
    if (!slip[i].is_none()) c.slip = slip[i].cast<VectorXd>();
    s.contacts.push_back(c);
  }
  for (size_t k = 0; k < ranges.size(); ++k) {
    if (ranges[k].cols() != 2)
      throw Error("GraspSystem: ranges[" + std::to_string(k) + "]: expected (n, 2) vertices (torque N m, speed rad/s)");
    OperatingRange::Polygon poly;
    for (int v = 0; v < ranges[k].rows(); ++v) poly.emplace_back(ranges[k](v, 0), ranges[k](v, 1));
    try {
      s.ranges.push_back(OperatingRange::Uniform(poly));
    } catch (const Error& e) {
      throw Error("GraspSystem: ranges[" + std::to_string(k) + "]: " + e.what());
    }
    s.range_names.push_back("range" + std::to_string(k));
  }
  std::vector<double> g(M, 0.0);
  if (!gravity_torques.is_none()) g = gravity_torques.cast<std::vector<double>>();
  if (static_cast<int>(g.size()) != M)
    throw Error("GraspSystem: gravity_torques: expected " + std::to_string(M) + " numbers (one per joint), got " +
                std::to_string(g.size()));
  std::vector<int> jr = joint_ranges;
  if (jr.empty()) jr.assign(M, 0);
  if (static_cast<int>(jr.size()) != M)
    throw Error("GraspSystem: joint_ranges: expected " + std::to_string(M) + " indexes (one per joint), got " +
                std::to_string(jr.size()));
  for (int j = 0; j < M; ++j) s.joints.push_back({"j" + std::to_string(j), jr[j], g[j]});
  s.refs = Rows(refs, D, "refs");
  s.rvds = Rows(rvds, D, "rvds");
  if (!rvds_cone.is_none()) s.rvds_cone = Rows(rvds_cone.cast<RowMatrix>(), D, "rvds_cone");
  s.object_origin = object_origin.is_none() ? VectorXd::Zero(d) : object_origin.cast<VectorXd>();
  s.friction_cone_sides = friction_cone_sides;
  if (friction_cone == "circumscribed") {
    s.friction_cone = FrictionCone::kCircumscribed;
  } else if (friction_cone == "inscribed") {
    s.friction_cone = FrictionCone::kInscribed;
  } else {
    throw Error("GraspSystem: friction_cone: '" + friction_cone + "' is not circumscribed or inscribed");
  }
  try {
    s.Finalize();
  } catch (const Error& e) {
    throw Error(std::string("GraspSystem: ") + e.what());
  }
  return s;
}

// The measure with the binding pair's contact forces (its LP re-solved from its basis).
py::dict MeasureWith(MeasureWorkspace& ws, const GraspSystem& s, const MeasureOptions& o, bool forces);

py::dict MeasureDict(const MeasureResult& r, const GraspSystem& s, const std::vector<VectorXd>& forces) {
  py::dict out;
  out["forces"] = Stack(forces, s.dimension);
  out["status"] = std::string(ToString(r.status));
  out["tvmmp"] = r.tvmmp;
  out["binding_refs"] = r.binding_refs;
  out["binding_rvds"] = r.binding_rvds;
  out["failed_refs"] = r.failed_refs;
  out["robust"] = r.robust;
  out["reason"] = r.reason;
  out["lp_count"] = r.lp_count;
  Eigen::MatrixXi pairs(static_cast<int>(r.pairs.size()), 2);
  VectorXd alphas(static_cast<int>(r.pairs.size()));
  std::vector<std::string> statuses;
  for (size_t i = 0; i < r.pairs.size(); ++i) {
    pairs(static_cast<int>(i), 0) = r.pairs[i].refs;
    pairs(static_cast<int>(i), 1) = r.pairs[i].rvds;
    alphas[static_cast<int>(i)] = r.pairs[i].alpha;
    statuses.push_back(ToString(r.pairs[i].status));
  }
  out["pairs"] = pairs;
  out["alphas"] = alphas;
  out["pair_statuses"] = statuses;
  out["distribution"] = Stack(r.distribution, s.twist_dim());
  return out;
}

py::dict MeasureWith(MeasureWorkspace& ws, const GraspSystem& s, const MeasureOptions& o, bool with_forces) {
  MeasureResult r;
  std::vector<VectorXd> forces;
  {
    py::gil_scoped_release release;
    ws.Evaluate(s, o, &r);
    if (with_forces && r.status == LpStatus::kOptimal) forces = ws.Sensitivity(s, o, r).forces;
  }
  return MeasureDict(r, s, forces);
}

py::dict PolytopeDict(const PolytopeResult& r, const GraspSystem& s) {
  py::dict out;
  out["status"] = std::string(ToString(r.status));
  out["reason"] = r.reason;
  out["affine_dimension"] = r.affine_dimension;
  out["origin"] = r.origin;
  out["basis"] = r.basis;
  out["vertices"] = Stack(r.vertices, s.twist_dim());
  const int k = std::max(r.affine_dimension, 0);
  RowMatrix normals(static_cast<int>(r.facets.size()), k);
  VectorXd offsets(static_cast<int>(r.facets.size()));
  for (size_t i = 0; i < r.facets.size(); ++i) {
    normals.row(static_cast<int>(i)) = r.facets[i].normal.transpose();
    offsets[static_cast<int>(i)] = r.facets[i].offset;
  }
  out["facet_normals"] = normals;
  out["facet_offsets"] = offsets;
  out["volume"] = r.volume;
  out["relative_volume"] = r.relative_volume;
  out["tolerance"] = r.tolerance;
  out["volume_error_bound"] = r.volume_error_bound;
  out["rounding"] = r.rounding;
  out["rounding_center"] = r.rounding_center;
  out["unbounded_direction"] = r.unbounded_direction;
  out["failed_refs"] = r.failed_refs;
  out["lp_count"] = r.stats.lp_count;
  return out;
}

Eigen::Isometry3d PoseFrom(const py::object& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (m.is_none()) return T;
  const Eigen::Matrix4d M = m.cast<Eigen::Matrix4d>();
  if (!M.allFinite()) throw Error("pose: non-finite entries");
  if (!(M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).isZero(1e-9))
    throw Error("pose: the last row of a 4 x 4 pose must be [0, 0, 0, 1]");
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if (!(R.transpose() * R - Eigen::Matrix3d::Identity()).isZero(1e-6) || R.determinant() < 0) {
    throw Error("pose: the rotation block is not a rotation matrix");
  }
  T.linear() = R;
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

planner::PlannerOptions OptionsFrom(const py::dict& kw) {
  planner::PlannerOptions o;
  for (const auto& item : kw) {
    const std::string k = item.first.cast<std::string>();
    const py::handle v = item.second;
    auto integer = [&]() {
      if (!py::isinstance<py::int_>(v) || py::isinstance<py::bool_>(v))
        throw Error("option " + k + ": expected an integer");
      return v.cast<long long>();
    };
    auto number = [&]() {
      if (!py::isinstance<py::int_>(v) && !py::isinstance<py::float_>(v))
        throw Error("option " + k + ": expected a number");
      return v.cast<double>();
    };
    if (k == "time_limit")
      o.time_limit = number();
    else if (k == "threads")
      o.threads = static_cast<int>(integer());
    else if (k == "max_candidates")
      o.search.max_candidates = static_cast<int>(integer());
    else if (k == "whole_candidates")
      o.search.whole_candidates = static_cast<int>(integer());
    else if (k == "rescue_candidates")
      o.search.rescue_candidates = static_cast<int>(integer());
    else if (k == "profile_candidates")
      o.search.profile_candidates = static_cast<int>(integer());
    else if (k == "local_search_starts")
      o.search.ascent_starts = static_cast<int>(integer());
    else if (k == "library_target")
      o.search.library_target = static_cast<int>(integer());
    else if (k == "refine_evaluations")
      o.refine.evaluations = static_cast<int>(integer());
    else if (k == "refine_starts")
      o.refine.starts = static_cast<int>(integer());
    else if (k == "ascent_steps")
      o.refine.ascent_steps = static_cast<int>(integer());
    else if (k == "num_grasps")
      o.num_grasps = static_cast<int>(integer());
    else if (k == "approach_iterations")
      o.approach.iterations = o.approach.free_iterations = static_cast<int>(integer());
    else if (k == "library_iterations")
      o.approach.library_iterations = static_cast<int>(integer());
    else if (k == "friction_safety")
      o.contact.friction_safety = number();
    else if (k == "sharp_edge_margin")
      o.contact.sharp_edge_margin = number();
    else if (k == "link_clearance")
      o.contact.link_clearance = number();
    else
      throw Error("unknown option '" + k +
                  "' (time_limit, threads, max_candidates, whole_candidates, rescue_candidates, profile_candidates, "
                  "local_search_starts, "
                  "library_target, refine_evaluations, "
                  "refine_starts, ascent_steps, num_grasps, approach_iterations, library_iterations, friction_safety, "
                  "sharp_edge_margin, link_clearance)");
  }
  std::string why;
  if (!o.IsValid(&why)) throw Error("planner options: " + why);
  return o;
}

}  // namespace
}  // namespace tvmmp::python

namespace {

// tvmmp.Error: the C++ tvmmp::Error reaches Python as ValueError.
void RegisterErrors() {
  using namespace tvmmp;
  using namespace tvmmp::python;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

// GraspSystem and the instance file readers.
void BindGraspSystem(py::module_& m) {
  using namespace tvmmp;
  using namespace tvmmp::python;
  py::class_<GraspSystem>(m, "GraspSystem", R"doc(
A grasp system (metric/spec.md section 2): contacts, joints with their torque-velocity operating ranges,
REFS (required external force set) and RVDS (required velocity direction set) vertices.
Units: SI (m, N, N m, rad/s); frames: world. Build it from arrays or with load_instance().)doc")
      .def(py::init(&MakeSystem), py::arg("positions"), py::arg("normals"), py::arg("jacobians"), py::arg("states"),
           py::arg("mu"), py::arg("ranges"), py::arg("joint_ranges") = std::vector<int>{},
           py::arg("gravity_torques") = py::none(), py::arg("refs"), py::arg("rvds"),
           py::arg("object_origin") = py::none(), py::arg("names") = py::none(), py::arg("slips") = py::none(),
           py::arg("environment") = py::none(), py::arg("friction_cone_sides") = 16,
           py::arg("friction_cone") = "circumscribed", py::arg("rvds_cone") = py::none(), R"doc(
GraspSystem(positions, normals, jacobians, states, mu, ranges, joint_ranges=[], gravity_torques=None,
            refs, rvds, object_origin=None, names=None, slips=None, environment=None,
            friction_cone_sides=16, friction_cone="circumscribed", rvds_cone=None)

positions:  (n, d) contact points p_i [m], d = 3 (spatial) or 2 (planar)
normals:    (n, d) unit normals n_i pointing INTO the object
jacobians:  n arrays (d, M): finger point velocity = J_i qdot [m/s per rad/s]
states:     n of "F" (static friction), "N" (frictionless), "S" (sliding), "D" (detaching)
mu:         friction coefficient, one number or n
ranges:     operating-range polygons, each (k, 2) vertices (torque [N m], speed [rad/s]) in the
            first quadrant, used in every quadrant
joint_ranges: range index per joint (default all 0); gravity_torques: (M,) [N m]
refs:       (K, D) REFS vertices w_k, wrenches on the object [N, N m]; D = 6 (spatial) or 3
rvds:       (R, D) RVDS vertices rhat_l, object twists [m/s, rad/s]
object_origin: (d,) the point the twists and wrenches refer to [m] (default 0)
slips:      per contact None or (d,) slip direction (S points only); environment: per contact bool
Raises ValueError with the loader's one-line message for bad input.)doc")
      .def_property_readonly("dimension", [](const GraspSystem& s) { return s.dimension; })
      .def_property_readonly("twist_dim", &GraspSystem::twist_dim)
      .def_property_readonly("num_joints", &GraspSystem::num_joints)
      .def_property_readonly("num_contacts", [](const GraspSystem& s) { return static_cast<int>(s.contacts.size()); })
      .def_property_readonly(
          "positions",
          [](const GraspSystem& s) {
            std::vector<VectorXd> v;
            for (const Contact& c : s.contacts) v.push_back(c.position);
            return Stack(v, s.dimension);
          },
          "(n, d) contact points [m]")
      .def_property_readonly(
          "normals",
          [](const GraspSystem& s) {
            std::vector<VectorXd> v;
            for (const Contact& c : s.contacts) v.push_back(c.normal);
            return Stack(v, s.dimension);
          },
          "(n, d) unit normals into the object")
      .def_property_readonly(
          "jacobians",
          [](const GraspSystem& s) {
            std::vector<MatrixXd> v;
            for (const Contact& c : s.contacts) v.push_back(c.jacobian);
            return v;
          },
          "n arrays (d, M)")
      .def_property_readonly("states",
                             [](const GraspSystem& s) {
                               std::vector<std::string> v;
                               for (const Contact& c : s.contacts) v.push_back(ToString(c.state));
                               return v;
                             })
      .def_property_readonly(
          "gravity_torques",
          [](const GraspSystem& s) {
            VectorXd g(s.num_joints());
            for (int j = 0; j < s.num_joints(); ++j) g[j] = s.joints[j].gravity_torque;
            return g;
          },
          "(M,) [N m]")
      .def_property_readonly(
          "refs", [](const GraspSystem& s) { return Stack(s.refs, s.twist_dim()); }, "(K, D) [N, N m]")
      .def_property_readonly(
          "rvds", [](const GraspSystem& s) { return Stack(s.rvds, s.twist_dim()); }, "(R, D) [m/s, rad/s]")
      .def("to_yaml", &FormatInstance, "The system as tvmmp-instance/1 YAML text.")
      .def(py::pickle([](const GraspSystem& s) { return FormatInstance(s); },
                      [](const std::string& text) { return ParseInstance(text, "GraspSystem (unpickled)"); }))
      .def(
          "save", [](const GraspSystem& s, const std::string& path) { SaveInstance(s, path); }, py::arg("path"),
          "Writes the system as a tvmmp-instance/1 file (atomically).")
      .def("__repr__", [](const GraspSystem& s) {
        return "<tvmmp.GraspSystem d=" + std::to_string(s.dimension) +
               " contacts=" + std::to_string(s.contacts.size()) + " joints=" + std::to_string(s.num_joints()) +
               " refs=" + std::to_string(s.refs.size()) + " rvds=" + std::to_string(s.rvds.size()) + ">";
      });

  m.def(
      "load_instance",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return LoadInstance(path);
      },
      py::arg("path"), R"doc(
load_instance(path) -> GraspSystem

Reads a tvmmp-instance/1 YAML file (metric/spec.md section 6). Raises ValueError naming the file and the
field for bad input.)doc");
}

// MeasureWorkspace, measure and polytope.
void BindMetric(py::module_& m) {
  using namespace tvmmp;
  using namespace tvmmp::python;
  py::class_<MeasureWorkspace>(m, "MeasureWorkspace", R"doc(
Keeps the GLPK problem and the simplex bases between evaluations: re-evaluating grasps of the
same structure in a loop is several times faster than measure(). One per thread.)doc")
      .def(py::init<>())
      .def(
          "evaluate",
          [](MeasureWorkspace& ws, const GraspSystem& s, bool robust, bool exact, bool forces) {
            MeasureOptions o;
            o.robust = robust;
            o.exact = exact;
            return MeasureWith(ws, s, o, forces);
          },
          py::arg("system"), py::arg("robust") = false, py::arg("exact") = false, py::arg("forces") = false,
          "evaluate(system, robust=False, exact=False, forces=False) -> dict, as measure(); the contact forces\n"
          "only with forces=True (one more LP, from the binding pair's optimal basis).")
      .def(
          "tvmmp",
          [](MeasureWorkspace& ws, const GraspSystem& s) {
            MeasureResult r;
            {
              py::gil_scoped_release release;
              ws.Evaluate(s, {}, &r);
            }
            return r.tvmmp;
          },
          py::arg("system"), "tvmmp(system) -> float: TVMMP alone (NaN unless optimal), the cheapest call.")
      .def_property_readonly("rebuilds", &MeasureWorkspace::rebuilds, "LP structures built from scratch so far");

  m.def(
      "measure",
      [](const GraspSystem& s, bool robust, bool exact, bool forces) {
        MeasureOptions o;
        o.robust = robust;
        o.exact = exact;
        MeasureWorkspace ws;
        return MeasureWith(ws, s, o, forces);
      },
      py::arg("system"), py::arg("robust") = false, py::arg("exact") = false, py::arg("forces") = true, R"doc(
measure(system, robust=False, exact=False, forces=True) -> dict

TVMMP (eqs. (27)-(29)): alpha_kl = max alpha with rdot = alpha rhat_l while holding w_k, and
TVMMP = min over pairs [m/s or rad/s, as the RVDS]. Keys:
  status        "optimal", "infeasible" (a REFS vertex cannot be held: failed_refs), "unbounded",
                or "failed" (GLPK); never raised
  tvmmp         alpha* (NaN unless optimal or unbounded; inf when unbounded)
  binding_refs, binding_rvds   the pair reaching the minimum (-1 when none); binding: the
                (refs, rvds) tuple or None
  pairs (P, 2) int, alphas (P,), pair_statuses   every (REFS, RVDS) pair solved
  distribution  (R, D) Remark 4: (min_k alpha_kl) rhat_l
  forces        (n, d) contact forces on the object [N] at the binding pair's optimum (F: f_i;
                N, S: lambda_i along their force direction; D: 0); one optimal distribution of
                possibly many; (0, d) unless optimal or with forces=False
  reason, failed_refs, robust, lp_count
robust=True: one shared joint motion for every REFS vertex (never larger). exact=True confirms
every LP with GLPK's exact simplex. Raises ValueError when no RVDS vertex is non-zero.)doc");

  m.def(
      "polytope",
      [](const GraspSystem& s, double tolerance, bool volume, bool rounded) {
        PolytopeOptions o;
        o.tolerance = tolerance;
        o.volume = volume;
        o.rounded = rounded;
        PolytopeResult r;
        {
          py::gil_scoped_release release;
          r = ComputeTvmp(s, o);
        }
        return PolytopeDict(r, s);
      },
      py::arg("system"), py::arg("tolerance") = 1e-4, py::arg("volume") = true, py::arg("rounded") = false, R"doc(
polytope(system, tolerance=1e-4, volume=True, rounded=False) -> dict

The velocity polytope S_ov (TVMP, Problem 1) and its volume (TVMM). Keys:
  status            "ok", "infeasible", "unbounded", "failed"
  affine_dimension  k; origin (D,), basis (k, D) orthonormal rows of the affine hull
  vertices (n, D)   twists [m/s, rad/s]
  facet_normals (m, k), facet_offsets (m,)   normal . (basis (rdot - origin)) <= offset; also
                    facets [{"normal", "offset"}] as the CLI writes them
  volume (D-dim, 0 when k < D), relative_volume (k-dim), volume_error_bound (relative
                    over-estimate at most), tolerance (in the coordinates z; z = y unless rounded)
  rounding (k, k), rounding_center (k,)   y = rounding_center + rounding z, y = basis rdot
  unbounded_direction, failed_refs, reason, lp_count
tolerance, in [0, 1), is relative to the polytope's radius; with rounded=True, to its extent in
the rounded coordinates z, where it is about as wide in every direction (see the README); 0 is
the exact polytope (to the LPs' round-off). ValueError outside [0, 1).)doc");
}

// Hand and its loaders.
void BindHand(py::module_& m) {
  using namespace tvmmp;
  using namespace tvmmp::python;
  py::class_<geometry::Hand>(m, "Hand", R"doc(
A hand model (YAML or URDF): links, joints, fingers. q is the actuated coordinates [rad or m]
in the hand's order (dof_names); poses are 4 x 4 homogeneous matrices in the world [m].)doc")
      .def_static(
          "load",
          [](const std::string& path) {
            py::gil_scoped_release release;
            return geometry::LoadHand(path);
          },
          py::arg("path"), "Hand.load(path) -> Hand: a tvmmp-hand/1 YAML or a URDF (fingertips inferred).")
      .def_property_readonly("name", [](const geometry::Hand& h) { return h.name; })
      .def_property_readonly("num_dofs", &geometry::Hand::num_dofs)
      .def_property_readonly("dof_names",
                             [](const geometry::Hand& h) {
                               std::vector<std::string> v;
                               for (int i = 0; i < h.num_dofs(); ++i) v.push_back(h.dof(i).name);
                               return v;
                             })
      .def_property_readonly("link_names",
                             [](const geometry::Hand& h) {
                               std::vector<std::string> v;
                               for (const auto& l : h.links) v.push_back(l.name);
                               return v;
                             })
      .def_property_readonly("finger_names",
                             [](const geometry::Hand& h) {
                               std::vector<std::string> v;
                               for (const auto& f : h.fingers) v.push_back(f.name);
                               return v;
                             })
      .def_property_readonly("lower", &geometry::Hand::LowerLimits, "(M,) lower joint limits")
      .def_property_readonly("upper", &geometry::Hand::UpperLimits, "(M,) upper joint limits")
      .def_property_readonly("open_pose", [](const geometry::Hand& h) { return h.open_pose; })
      .def_property_readonly(
          "free", [](const geometry::Hand& h) { return h.mount == geometry::Mount::kFree; },
          "whether the hand's base (wrist) is free (mounted on an arm) or fixed")
      .def_property_readonly("base_pose", [](const geometry::Hand& h) { return Eigen::Matrix4d(h.base_pose.matrix()); })
      .def(
          "fk",
          [](const geometry::Hand& h, const VectorXd& q, const py::object& base) {
            const Eigen::Isometry3d B = base.is_none() ? h.base_pose : PoseFrom(base);
            const geometry::HandState st = geometry::ForwardKinematics(h, q, B);
            std::vector<Eigen::Matrix4d> poses;
            for (const auto& T : st.link_pose) poses.push_back(T.matrix());
            return poses;
          },
          py::arg("q"), py::arg("base") = py::none(), R"doc(
fk(q, base=None) -> list of 4 x 4 arrays: every link's pose in the world (link_names order), the
base at `base` (4 x 4; default the hand's base_pose).)doc")
      .def(
          "jacobian",
          [](const geometry::Hand& h, const VectorXd& q, const std::string& link, const py::object& point,
             const py::object& base) {
            const Eigen::Isometry3d B = base.is_none() ? h.base_pose : PoseFrom(base);
            const geometry::HandState st = geometry::ForwardKinematics(h, q, B);
            const int l = h.LinkIndex(link);
            const Eigen::Vector3d p = point.is_none() ? Eigen::Vector3d::Zero() : point.cast<Eigen::Vector3d>();
            MatrixXd J(6, h.num_dofs());
            J.topRows(3) = geometry::PointJacobian(h, st, l, st.link_pose[l] * p);
            J.bottomRows(3) = geometry::AngularJacobian(h, st, l);
            return J;
          },
          py::arg("q"), py::arg("link"), py::arg("point") = py::none(), py::arg("base") = py::none(), R"doc(
jacobian(q, link, point=None, base=None) -> (6, M) array: rows 0-2 the world velocity of `point`
(link frame [m], default the link origin) [m/s per rad/s], rows 3-5 the link's angular velocity.)doc")
      .def(
          "gravity_torques",
          [](const geometry::Hand& h, const VectorXd& q, const py::object& base) {
            const Eigen::Isometry3d B = base.is_none() ? h.base_pose : PoseFrom(base);
            return geometry::GravityTorque(h, geometry::ForwardKinematics(h, q, B));
          },
          py::arg("q"), py::arg("base") = py::none(),
          "gravity_torques(q, base=None) -> (M,) [N m]: the joint torques that hold the hand's own links against "
          "gravity (g_f).")
      .def("__repr__", [](const geometry::Hand& h) {
        return "<tvmmp.Hand '" + h.name + "' dofs=" + std::to_string(h.num_dofs()) +
               " fingers=" + std::to_string(h.fingers.size()) + ">";
      });
}

// plan_grasp and evaluate_grasp (their JSON, parsed in tvmmp/__init__.py).
void BindPlanner(py::module_& m) {
  using namespace tvmmp;
  using namespace tvmmp::python;
  m.def("_plan_grasp_json", [](const std::string& object, const std::string& task, const std::string& hand,
                               std::uint64_t seed, const std::string& data, const py::dict& kw) {
    planner::PlannerOptions o = OptionsFrom(kw);
    o.seed = seed;
    apps::PlanJob job;
    job.object = object;
    job.task = task;
    job.hand = hand;
    py::gil_scoped_release release;
    const apps::PlanOutcome out = apps::RunJob(job, data, o);
    return apps::ResultJson(out.result, out.hand, out.object, out.task);
  });
  m.def("_evaluate_grasp_json", [](const std::string& object, const std::string& task, const std::string& hand,
                                   const VectorXd& q, const py::object& base, const RowMatrix& contacts,
                                   const std::string& data, const py::dict& kw) {
    const planner::PlannerOptions o = OptionsFrom(kw);
    const Eigen::Isometry3d B = PoseFrom(base);
    std::vector<Eigen::Vector3d> points;
    if (contacts.cols() != 3) throw Error("evaluate_grasp: contacts: expected (F, 3) points [m]");
    for (int i = 0; i < contacts.rows(); ++i) points.push_back(contacts.row(i).transpose());
    py::gil_scoped_release release;
    const geometry::Hand h = geometry::LoadHand(planner::ResolveNamed(hand, data + "/configs/hands", "hand"));
    const planner::Task t = planner::LoadTask(planner::ResolveNamed(task, data + "/configs/tasks", "task"));
    const planner::ObjectModel ob = planner::LoadObject(
        planner::ResolveNamed(object, data + "/configs/objects", "object"), data + "/configs/objects");
    const planner::PlanResult r = planner::EvaluateGrasp(h, ob, t, q, base.is_none() ? h.base_pose : B, points, o);
    return apps::ResultJson(r, h, ob, t);
  });
}

}  // namespace

PYBIND11_MODULE(_tvmmp, m) {
  m.doc() = "TVMMP: joint torque-velocity pair based manipulability of grasps (Watanabe, IROS 2008).";
  RegisterErrors();
  BindGraspSystem(m);
  BindMetric(m);
  BindHand(m);
  BindPlanner(m);
  m.attr("SOURCE_DATA_DIR") = std::string(TVMMP_DATA_DIR);
  m.attr("INSTALL_DATA_DIR") = std::string(TVMMP_INSTALL_DATA_DIR);
  m.attr("BUILD_DIR") = std::string(TVMMP_BUILD_DIR);
}

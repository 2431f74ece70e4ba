#include "tvmmp/metric/friction_margin.h"

#include <cmath>
#include <limits>

#include "tvmmp/error.h"

namespace tvmmp {

double RequiredFriction(const GraspSystem& system, double mu_max, double tolerance, MeasureWorkspace* workspace) {
  if (!(mu_max > 0) || !(tolerance > 0)) throw Error("required friction: mu_max and tolerance must be positive");
  // Holding does not depend on the direction to move in: one non-zero RVDS vertex is enough,
  // one LP per REFS vertex.
  GraspSystem s = system;
  s.rvds.clear();
  for (const VectorXd& r : system.rvds) {
    if (r.norm() > 0) {
      s.rvds.push_back(r);
      break;
    }
  }
  if (s.rvds.empty()) throw Error("required friction: the system has no non-zero RVDS vertex");
  MeasureWorkspace local;
  MeasureWorkspace& ws = workspace ? *workspace : local;
  MeasureResult result;
  auto holds = [&](double mu) {
    for (Contact& c : s.contacts) {
      if (!c.environment && (c.state == ContactState::kF || c.state == ContactState::kS)) c.mu = mu;
    }
    ws.Evaluate(s, {}, &result);
    return result.status == LpStatus::kOptimal || result.status == LpStatus::kUnbounded;
  };
  if (!holds(mu_max)) return std::numeric_limits<double>::quiet_NaN();
  // Without friction as frictionless (N) contacts: a friction pyramid of mu = 0 folds onto its
  // normal, and GLPK took 0.3 s (a hundred times the other LPs) to call such LPs infeasible.
  // Holding at alpha = 0 is about the forces only, which are the same.
  {
    GraspSystem n = s;
    for (Contact& c : n.contacts) {
      if (!c.environment && (c.state == ContactState::kF || c.state == ContactState::kS)) {
        c.state = ContactState::kN;
        c.slip.resize(0);
      }
    }
    n.Finalize();
    ws.Evaluate(n, {}, &result);
    if (result.status == LpStatus::kOptimal || result.status == LpStatus::kUnbounded) return 0.0;
  }
  double lo = 0.0, hi = mu_max;  // lo fails, hi holds
  while (hi - lo > tolerance) {
    const double mid = 0.5 * (lo + hi);
    (holds(mid) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace tvmmp

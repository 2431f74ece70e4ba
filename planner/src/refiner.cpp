#include "refiner.h"

#include <algorithm>
#include <exception>
#include <nlopt.hpp>
#include <vector>

namespace tvmmp::planner {

namespace {

// The grasp with every contact of `start` moved by x (two tangent coordinates per finger, m),
// the hand by IK onto them, checked, and followed along the trajectory; its minimum TVMMP, or 0
// when it is not a valid grasp.
double Evaluate(Evaluator& ev, const Candidate& start, const std::vector<double>& x, Followed* out) {
  const GraspProblem& p = ev.problem();
  const size_t F = p.hand.fingers.size();
  Candidate c = start;
  std::vector<Eigen::Vector3d> points(F), inward(F);
  std::vector<int> parts(F);
  for (size_t f = 0; f < F; ++f) {
    parts[f] = start.contacts[f].part;
    c.contacts[f] = ev.Moved(static_cast<int>(f), start.contacts[f], x[2 * f], x[2 * f + 1]);
    points[f] = p.start * c.contacts[f].point;
    inward[f] = -(p.start.linear() * c.contacts[f].outward);
  }
  const geometry::IkResult ik = ev.Touch(c.base, points, inward, parts, start.q);
  if (!ik.reached) return 0.0;
  c.q = ik.q;
  ev.scene().SetObject(p.start);
  const geometry::HandState s = geometry::ForwardKinematics(p.hand, c.q, c.base);
  ev.scene().SetHand(s);
  if (ev.scene().Check(std::vector<bool>(F, true))) return 0.0;
  for (size_t f = 0; f < F; ++f) {
    if (ev.Physical(static_cast<int>(f), s, &c.contacts[f])) return 0.0;
  }
  out->grasp = c;
  if (ev.Profile(c, &out->profile)) return 0.0;
  return MinOf(out->profile);
}

// One BOBYQA run from `start`, its evaluations and best grasp recorded into *out.
void RefineRound(Evaluator& ev, const Followed& start, const RunClock& clock, Refinement* out);
// Gradient ascent from out->best on the surface: a step along the gradient re-centred at every
// iterate (Moved() is the retraction), its length halved until the minimum TVMMP rises.
void Ascend(Evaluator& ev, const RunClock& clock, Refinement* out);

}  // namespace

Refinement Refine(Evaluator& ev, const Followed& start, const RunClock& clock) {
  const RefineOptions& o = ev.problem().options.refine;
  Refinement r;
  r.best = start;
  r.before = r.after = MinOf(start.profile);
  // Rounds: each a BOBYQA run in the box about the best grasp so far, while a round improves.
  for (int round = 0; round < o.rounds && o.evaluations > 0 && !clock.OutOfTime(); ++round) {
    const double was = r.after;
    const Followed from = r.best;
    RefineRound(ev, from, clock, &r);
    if (!(r.after > was * (1.0 + 1e-6))) break;
  }
  if (o.ascent_steps > 0) Ascend(ev, clock, &r);
  return r;
}

namespace {
void RefineRound(Evaluator& ev, const Followed& start, const RunClock& clock, Refinement* out) {
  const RefineOptions& o = ev.problem().options.refine;
  const unsigned n = static_cast<unsigned>(2 * ev.problem().hand.fingers.size());
  Refinement& r = *out;
  struct Data {
    Evaluator* ev;
    const Followed* start;
    const RunClock* clock;
    Refinement* r;
    std::exception_ptr error;  // NLopt's C++ wrapper swallows the objective's exceptions
  } data{&ev, &start, &clock, &r, nullptr};
  nlopt::opt opt(nlopt::LN_BOBYQA, n);
  opt.set_lower_bounds(std::vector<double>(n, -2 * o.step));
  opt.set_upper_bounds(std::vector<double>(n, 2 * o.step));
  opt.set_initial_step(std::vector<double>(n, 0.5 * o.step));
  opt.set_maxeval(o.evaluations);
  opt.set_xtol_abs(1e-5);
  opt.set_max_objective(
      [](unsigned m, const double* x, double*, void* d) {
        auto* dd = static_cast<Data*>(d);
        if (dd->clock->OutOfTime()) throw nlopt::forced_stop();
        ++dd->r->evaluations;
        try {
          Followed trial;
          const double v = Evaluate(*dd->ev, dd->start->grasp, std::vector<double>(x, x + m), &trial);
          if (v > dd->r->after) {
            dd->r->after = v;
            dd->r->best = trial;
          }
          return v;
        } catch (...) {
          dd->error = std::current_exception();
          throw nlopt::forced_stop();
        }
      },
      &data);
  std::vector<double> x(n, 0.0);
  double value = 0.0;
  try {
    opt.optimize(x, value);
  } catch (const std::exception&) {
    // NLopt's roundoff or forced stops (the time limit): keep the best point seen.
  }
  if (data.error) std::rethrow_exception(data.error);
}

// The element of least norm of the convex hull of `g` (Frank-Wolfe with exact line search):
// the steepest ascent direction of the minimum of the pieces whose gradients they are.
Eigen::VectorXd LeastNormInHull(const std::vector<Eigen::VectorXd>& g) {
  Eigen::VectorXd x = g[0];
  for (int it = 0; it < 200 && g.size() > 1; ++it) {
    size_t best = 0;
    for (size_t i = 1; i < g.size(); ++i) {
      if (g[i].dot(x) < g[best].dot(x)) best = i;
    }
    const Eigen::VectorXd d = g[best] - x;
    const double dd = d.squaredNorm();
    if (dd <= 0.0 || -x.dot(d) <= 1e-12 * x.squaredNorm()) break;  // x is the least-norm point
    x += std::clamp(-x.dot(d) / dd, 0.0, 1.0) * d;
  }
  return x;
}

void Ascend(Evaluator& ev, const RunClock& clock, Refinement* out) {
  const RefineOptions& o = ev.problem().options.refine;
  Refinement& r = *out;
  const double longest = 2 * o.step, shortest = 1e-4;
  double length = o.step;
  std::vector<Eigen::VectorXd> pieces;
  for (int k = 0; k < o.ascent_steps && !clock.OutOfTime(); ++k) {
    bool rose = false;
    // The pieces within 2 % of the minimum first (a direction raising every one of them goes
    // furthest), then the ties within 0.5 %, then the binding piece alone.
    for (double band : {0.02, 0.005, 0.0}) {
      if (rose || clock.OutOfTime()) break;
      if (!ev.Gradients(r.best.grasp, r.best.profile, band, &pieces)) return;
      ++r.gradients;
      const Eigen::VectorXd g = band > 0 ? LeastNormInHull(pieces) : pieces[0];
      if (!(g.norm() > 0)) continue;  // stationary with these pieces
      const Eigen::VectorXd d = g.normalized();
      for (double len = length; len >= shortest && !clock.OutOfTime(); len *= 0.5) {
        const Eigen::VectorXd x = len * d;
        Followed trial;
        ++r.evaluations;
        const double v = Evaluate(ev, r.best.grasp, std::vector<double>(x.data(), x.data() + x.size()), &trial);
        if (v > r.after) {
          r.after = v;
          r.best = trial;
          rose = true;
          length = std::min(2 * len, longest);
          break;
        }
      }
    }
    if (!rose) break;  // no piece's direction rises: a local maximum, or the edge of the valid grasps
  }
}
}  // namespace

}  // namespace tvmmp::planner

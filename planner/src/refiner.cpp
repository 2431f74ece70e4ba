#include "refiner.h"

#include <exception>
#include <vector>

#include <nlopt.hpp>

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
  for (size_t f = 0; f < F; ++f) {
    c.contacts[f] = ev.Moved(static_cast<int>(f), start.contacts[f], x[2 * f], x[2 * f + 1]);
    points[f] = p.start * c.contacts[f].point;
    inward[f] = -(p.start.linear() * c.contacts[f].outward);
  }
  const geometry::IkResult ik = ev.Touch(c.base, points, inward, start.q);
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
}  // namespace

}  // namespace tvmmp::planner

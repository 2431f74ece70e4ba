#include "candidate_sampler.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <ostream>
#include <thread>

#include "approach.h"
#include "parallel.h"

namespace tvmmp::planner {

namespace ob = ompl::base;
using geometry::HandState;

// The valid-state sampler registered with each thread's SpaceInformation: the candidate its
// owner numbers, as an OMPL state, valid when within the bounds and the checker accepts it.
class GraspStateSampler : public ob::ValidStateSampler {
 public:
  GraspStateSampler(const ob::SpaceInformation* si, CandidateSampler* owner)
      : ob::ValidStateSampler(si), owner_(owner) {
    name_ = "grasp contacts + IK";
  }
  bool sample(ob::State* state) override {
    owner_->proposal_ = owner_->Propose(owner_->index_, owner_->whole_);
    if (owner_->proposal_.reject) return false;
    ToState(owner_->p_, owner_->proposal_.base, owner_->proposal_.q, state);
    return si_->satisfiesBounds(state) && si_->isValid(state);
  }
  bool sampleNear(ob::State* state, const ob::State*, double) override { return sample(state); }

 private:
  CandidateSampler* owner_;
};

CandidateSampler::CandidateSampler(const GraspProblem& p, const PlacementLibrary* library)
    : p_(p), library_(library), ev_(p) {
  for (size_t f = 0; f < p.hand.fingers.size(); ++f) {
    const geometry::Finger& fi = p.hand.fingers[f];
    double extent = 0.0;
    for (const TipPart& part : p.tips[f].parts)
      extent = std::max(extent, (part.centre - fi.tip_point).norm() + part.radius - fi.tip_radius);
    tip_extent_.push_back(extent);
  }
  // A free wrist anywhere from which the open hand could reach the object.
  const Eigen::Vector3d c = p.start * p.object_center_local;
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(p.object_radius + p.hand_radius + 0.05);
  Eigen::Vector3d lo = c - r;
  lo.z() = std::max(lo.z(), p.table_height);
  si_ = std::make_shared<ob::SpaceInformation>(MakeSpace(p, lo, c + r));
  checker_ = std::make_shared<HandValidityChecker>(si_, p, HandValidityChecker::Mode::kGrasp);
  si_->setStateValidityChecker(checker_);
  si_->setValidStateSamplerAllocator(
      [this](const ob::SpaceInformation* si) { return std::make_shared<GraspStateSampler>(si, this); });
  si_->setup();
  sampler_ = si_->allocValidStateSampler();
  state_ = std::make_unique<ob::ScopedState<>>(si_);
}

// A free hand's wrist: the palm faces the object from a random direction a (from above or the
// side), a small gap in front of the object's extent along a, turned about a at random, and
// slid along the fingers' direction a little.
Eigen::Isometry3d CandidateSampler::SampleWrist(std::mt19937_64& rng) const {
  Eigen::Isometry3d B = Eigen::Isometry3d::Identity();
  for (int attempt = 0; attempt < p_.options.search.wrist_attempts; ++attempt) {
    B = WristOnce(rng);
    // The open hand must clear the table: the approach starts from it.
    if (ev_.FloorClearance(geometry::ForwardKinematics(p_.hand, p_.hand.open_pose, B)) >= 0.0) break;
  }
  return B;
}

// The wrist's rotation that puts the palm's normal along -a (facing the object from direction
// a) and the fingers' direction at angle phi about a.
Eigen::Matrix3d CandidateSampler::Facing(const Eigen::Vector3d& a, double phi) const {
  const Eigen::Vector3d e = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = (e - e.dot(a) * a).normalized(), t2 = a.cross(t1);
  const Eigen::Vector3d t = std::cos(phi) * t1 + std::sin(phi) * t2;  // the fingers' direction
  // Rotation taking (palm normal, finger direction) in the hand to (-a, t) in the world.
  Eigen::Matrix3d H, W;
  H << p_.palm_normal, p_.finger_dir, p_.palm_normal.cross(p_.finger_dir);
  W << -a, t, (-a).cross(t);
  return W * H.transpose();
}

Eigen::Isometry3d CandidateSampler::WristOnce(std::mt19937_64& rng) const {
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d c = p_.start * p_.object_center_local;
  Eigen::Vector3d a;
  do {
    a = Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
  } while (a.z() < 0.2);
  Eigen::Isometry3d B = Eigen::Isometry3d::Identity();
  B.linear() = Facing(a, 2 * M_PI * u(rng));
  const Eigen::Vector3d t = B.linear() * p_.finger_dir;
  const double extent = ((p_.object_vertices_world.colwise() - c).transpose() * a).maxCoeff();
  // The palm 5-30 mm from the object, farther by as much as the open fingers stand out in
  // front of it (so that fingers standing on the palm can straddle the object). Fingers that lie
  // along the palm reach in front of it by flexing: half of their wrists stand back as far as
  // the flexed tips still reach 5 mm past the object's middle (a small object is pinched with
  // the palm back, not pressed against the knuckles).
  double span = 0.025 + p_.palm_reach;
  if (!p_.fingers_stand() && u(rng) < 0.5) span = std::max(span, p_.finger_depth - extent - 0.005);
  const double gap = 0.005 + span * u(rng), slide = -0.04 + 0.06 * u(rng);
  const Eigen::Vector3d face = c + (extent + gap) * a + slide * t;
  B.translation() = face - B.linear() * p_.palm_face;
  return B;
}

bool CandidateSampler::Straddle(std::mt19937_64& rng, Candidate* c, std::vector<Eigen::Vector3d>* targets) const {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const size_t F = p_.hand.fingers.size();
  const Eigen::Vector3d centre = p_.start * p_.object_center_local;
  const Eigen::Matrix3Xd& V = p_.object_vertices_centred;
  for (int attempt = 0; attempt < p_.options.search.wrist_attempts; ++attempt) {
    Eigen::Isometry3d B = WristOnce(rng);
    const Eigen::Vector3d a = -(B.linear() * p_.palm_normal);  // from the object to the palm
    const Eigen::RowVectorXd along = a.transpose() * V;
    const double hi = along.maxCoeff(), lo = -along.minCoeff();
    // The object's silhouette about the axis through its centre along a.
    const double silhouette =
        std::sqrt(std::max(0.0, (p_.object_vertices_centred_norm2 - along.cwiseAbs2()).maxCoeff()));
    Eigen::VectorXd q = p_.hand.open_pose;
    double reach = std::numeric_limits<double>::infinity();  // the shallowest chosen tip's depth
    for (size_t f = 0; f < F; ++f) {
      const std::vector<FingerPose>& all = p_.preshapes[f];
      if (all.empty()) return false;
      const double clear = silhouette + p_.hand.fingers[f].tip_radius + 0.003;
      // Among the pre-shapes whose tip clears the silhouette, one of the deepest (within 30 % of
      // the deepest); none clearing it: one of the widest.
      double best_depth = -1.0, best_lateral = -1.0;
      for (const FingerPose& ps : all) {
        if (ps.lateral >= clear) best_depth = std::max(best_depth, ps.depth);
        best_lateral = std::max(best_lateral, ps.lateral);
      }
      std::vector<const FingerPose*> pick;
      for (const FingerPose& ps : all) {
        if (best_depth > 0 ? ps.lateral >= clear && ps.depth >= 0.7 * best_depth : ps.lateral >= 0.9 * best_lateral)
          pick.push_back(&ps);
      }
      const FingerPose& ps =
          *pick[std::min(pick.size() - 1, static_cast<size_t>(u(rng) * static_cast<double>(pick.size())))];
      for (size_t i = 0; i < p_.hand.fingers[f].own_dofs.size(); ++i)
        q[p_.hand.fingers[f].own_dofs[i]] = ps.q[static_cast<int>(i)];
      reach = std::min(reach, ps.depth);
    }
    // The tips at a level from the middle of the object's lower half to its top along a (lower
    // ones, closing, dive into the table or the object), the palm clear of the object.
    const double level = -0.5 * lo + u(rng) * (0.5 * lo + hi);
    const double distance = std::max(hi + 0.005 + 0.01 * u(rng), level + reach);
    const Eigen::Vector3d face = centre + distance * a;
    B.translation() = face - B.linear() * p_.palm_face;
    const HandState s = geometry::ForwardKinematics(p_.hand, q, B);
    if (ev_.FloorClearance(s) < 0.0) continue;
    c->base = B;
    c->q = q;
    targets->assign(F, centre);
    for (size_t f = 0; f < F; ++f) {
      const Eigen::Vector3d tip = s.link_pose[p_.hand.fingers[f].tip_link] * p_.hand.fingers[f].tip_point;
      (*targets)[f] = centre + std::clamp((tip - centre).dot(a), -0.8 * lo, 0.8 * hi) * a;
    }
    return true;
  }
  return false;
}

Candidate CandidateSampler::Propose(int index, bool whole) {
  std::mt19937_64 rng(Mix(p_.options.seed * 0x100000001b3ULL + static_cast<std::uint64_t>(index)));
  Candidate c;
  c.base = p_.free_hand ? SampleWrist(rng) : p_.hand.base_pose;
  const size_t F = p_.hand.fingers.size();
  c.contacts.resize(F);
  c.q = p_.hand.open_pose;
  // Finger f at placement pl: its contact and its own joints.
  const auto take = [&](size_t f, const Placement& pl) {
    c.contacts[f] = pl.contact;
    for (size_t k = 0; k < p_.hand.fingers[f].own_dofs.size(); ++k)
      c.q[p_.hand.fingers[f].own_dofs[k]] = pl.q[static_cast<int>(k)];
  };
  if (library_ != nullptr) {
    // A fixed hand: one placement per finger from the fingers' libraries.
    for (size_t f = 0; f < F; ++f) {
      const std::vector<Placement>& lib = (*library_)[f];
      if (lib.empty()) {
        c.reject = Rejection::kFingerCannotTouch;
        return c;
      }
      const size_t idx = std::uniform_int_distribution<size_t>(0, lib.size() - 1)(rng);
      const Placement& pl = lib[idx];
      c.placement.push_back(static_cast<int>(idx));
      take(f, pl);
    }
  } else if (whole) {
    // A free hand, the whole grasp at once: every finger in turn closes until it touches,
    // GraspIt!-style. Fingers that lie along the palm close from the open pose, each tip aimed at
    // its own random point of the object's core (the middle half of its bounding box): fingers
    // closing on the object from around it push against one another. Fingers that stand on the
    // palm are first pre-shaped around the object's silhouette (Straddle) and close towards its
    // axis at their tips' level. A finger that lands badly (near a sharp edge, into another
    // finger) is aimed again at another point of the core (near its first aim, if it
    // straddled), up to kAims times in all.
    constexpr int kAims = 3;
    std::vector<Eigen::Vector3d> straddle;
    if (p_.fingers_stand() && !Straddle(rng, &c, &straddle)) {
      c.reject = Rejection::kTablePenetration;
      return c;
    }
    std::uniform_real_distribution<double> u(0.25, 0.75);
    const Eigen::Vector3d box = p_.object_hi - p_.object_lo;
    std::vector<bool> placed(F, false);
    for (size_t f = 0; f < F; ++f) {
      Placement pl;
      Verdict why;
      for (int attempt = 0; attempt < kAims; ++attempt) {
        Eigen::Vector3d aim;
        if (straddle.empty()) {
          aim = p_.start * (p_.object_lo + Eigen::Vector3d(u(rng) * box.x(), u(rng) * box.y(), u(rng) * box.z()));
        } else {
          aim = straddle[f];
          if (attempt > 0)
            aim += p_.start.linear() *
                   Eigen::Vector3d((u(rng) - 0.5) * box.x(), (u(rng) - 0.5) * box.y(), (u(rng) - 0.5) * box.z());
        }
        why = Reach(static_cast<int>(f), c.base, c.q, aim, &placed, &pl);
        if (!why) break;
      }
      placed[f] = true;
      if (why) {
        c.reject = why;
        return c;
      }
      take(f, pl);
    }
  } else {
    // A free hand, finger by finger: each placed for this wrist, a few attempts each, each
    // preferring to push against the fingers placed before it.
    Eigen::Vector3d pushed = Eigen::Vector3d::Zero();  // sum of their inward normals (object frame)
    std::vector<bool> placed(F, false);
    for (size_t f = 0; f < F; ++f) {
      Placement pl;
      const Verdict why =
          Place(static_cast<int>(f), c.base, c.q, rng, p_.options.search.place_attempts, &pl, pushed, &placed);
      placed[f] = true;
      if (why) {
        c.reject = why;
        return c;
      }
      take(f, pl);
      pushed -= pl.contact.outward;
    }
  }
  return c;
}

Candidate CandidateSampler::Sample(int index, bool whole) {
  index_ = index;
  whole_ = whole;
  Candidate& c = proposal_;
  const bool valid = sampler_->sample(state_->get());
  if (c.reject) return c;
  if (!valid) {
    c.reject = si_->satisfiesBounds(state_->get()) ? checker_->last() : Rejection::kOutOfBounds;
    return c;
  }
  Score(&c);
  return c;
}

void CandidateSampler::Score(Candidate* c) {
  // The contacts where the tips are now (a dof shared by fingers moves the earlier ones).
  const HandState s = geometry::ForwardKinematics(p_.hand, c->q, c->base);
  for (size_t f = 0; f < c->contacts.size() && !c->reject; ++f)
    c->reject = ev_.Physical(static_cast<int>(f), s, &c->contacts[f]);
  if (!c->reject) c->reject = ev_.Score(ev_.System(c->q, c->base, p_.start, c->contacts, true), &c->tvmmp);
}

Candidate CandidateSampler::Variant(const Candidate& c, int f, int j, std::uint64_t tag) {
  Candidate v = c;
  v.reject.reset();
  const std::vector<int>& dofs = p_.hand.fingers[f].own_dofs;
  Placement pl;
  if (library_ != nullptr) {
    pl = (*library_)[f][j];
    v.placement[f] = j;
  } else {
    std::mt19937_64 rng(Mix(Mix(p_.options.seed ^ 0x5eedULL) ^ tag));
    std::vector<bool> others(p_.hand.fingers.size(), true);
    others[f] = false;
    v.reject = Place(f, v.base, v.q, rng, 1, &pl, Eigen::Vector3d::Zero(), &others);
    if (v.reject) return v;
  }
  v.contacts[f] = pl.contact;
  for (size_t k = 0; k < dofs.size(); ++k) v.q[dofs[k]] = pl.q[static_cast<int>(k)];
  ToState(p_, v.base, v.q, state_->get());
  if (!si_->satisfiesBounds(state_->get())) {
    v.reject = Rejection::kOutOfBounds;
  } else if (!si_->isValid(state_->get())) {
    v.reject = checker_->last();
  } else {
    Score(&v);
  }
  return v;
}

// A contact location for finger f: random finger poses, the physical contact of the fingertip
// sphere of the pose that comes closest to the surface (from outside), IK from that pose to
// touch it exactly, the finger's own checks (table, object, its tip in the band, the clearance
// of its other links), and the contact recomputed from where the tip ended up. `attempts` tries.
Verdict CandidateSampler::Place(int f, const Eigen::Isometry3d& base, const Eigen::VectorXd& q_rest,
                                std::mt19937_64& rng, int attempts, Placement* out, const Eigen::Vector3d& pushed,
                                const std::vector<bool>* placed) {
  const geometry::Finger& fi = p_.hand.fingers[f];
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Verdict last = Rejection::kNoReachableSurface;
  ev_.scene().SetObject(p_.start);
  const Eigen::Isometry3d to_object = p_.start.inverse();
  for (int attempt = 0; attempt < attempts; ++attempt) {
    geometry::SphereContact best_sc;
    Eigen::VectorXd q0;
    // Among random poses whose tips end within 5 cm of the surface (from outside), the closest,
    // less so when its contact would push the way the earlier fingers push (a one-sided grasp
    // cannot hold): that costs up to kOpposition of distance.
    constexpr double kReach = 0.05, kOpposition = 0.05;  // [m]
    const double weight = std::min(1.0, pushed.norm());
    const Eigen::Vector3d along = pushed.norm() > 1e-9 ? Eigen::Vector3d(pushed.normalized()) : Eigen::Vector3d::Zero();
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < p_.options.search.finger_poses; ++k) {
      Eigen::VectorXd q = q_rest;
      for (int i : fi.own_dofs) q[i] = p_.hand.dof(i).lower + u(rng) * (p_.hand.dof(i).upper - p_.hand.dof(i).lower);
      const HandState s = geometry::ForwardKinematics(p_.hand, q, base);
      if (p_.free_hand && ev_.FloorClearance(s) < 0.0) continue;
      const Eigen::Vector3d centre = to_object * (s.link_pose[fi.tip_link] * fi.tip_point);
      // Cheap first: the distance to the object's bounding box bounds the one to its surface.
      if ((centre - centre.cwiseMax(p_.object_lo).cwiseMin(p_.object_hi)).norm() >= std::min(best, kReach)) continue;
      const geometry::SphereContact sc = p_.object.surface->Touch(centre, fi.tip_radius);
      const double d = sc.distance + fi.tip_radius;  // centre to surface; negative inside
      if (d <= 0.0 || d >= kReach) continue;         // inside, or too far
      const double cost = d + kOpposition * weight * std::max(0.0, -sc.normal.dot(along));
      if (cost >= best) continue;
      const Eigen::Vector3d axis = to_object.linear() * (s.link_pose[fi.tip_link].linear() * p_.tip_axis[f]);
      if ((sc.point - centre).dot(axis) < 0.0) continue;  // behind the tip's cap
      if ((p_.start * sc.point).z() + fi.tip_radius * (p_.start.linear() * sc.normal).z() <
          p_.table_height + fi.tip_radius)
        continue;
      best = cost;
      best_sc = sc;
      q0 = q;
    }
    if (q0.size() == 0) continue;
    const Eigen::Vector3d w = p_.start * best_sc.point, inward = -(p_.start.linear() * best_sc.normal);
    // A finger with three or more joints of its own reaches the nearest point; one with fewer
    // (a coupled finger moves on a curve or a surface) closes onto the object where it meets it.
    Eigen::VectorXd q_touch;
    bool touched = false;
    int part = 0;
    if (fi.own_dofs.size() >= 3) {
      const geometry::IkResult ik = ev_.TouchOne(base, f, w, inward, q0);
      touched = ik.reached;
      q_touch = ik.q;
    } else {
      touched = ev_.CloseOnto(f, base, q0, &q_touch, &part);
    }
    if (!touched) {
      last = Rejection::kIkUnreachable;
      continue;
    }
    last = Settle(f, base, q_touch, part, placed, out);
    if (!last) return std::nullopt;
  }
  return last;
}

// Finger f touching the object at q_touch (its part `part`): the finger's own checks (table,
// object, its tip in the band, the clearance of its other links), backing out where the tip
// link's geometry beyond its sphere went in, no collision with the fingers already `placed`,
// and the physical contact recomputed from where the tip ended up.
Verdict CandidateSampler::Settle(int f, const Eigen::Isometry3d& base, Eigen::VectorXd q_touch, int part,
                                 const std::vector<bool>* placed, Placement* out) {
  const geometry::Finger& fi = p_.hand.fingers[f];
  HandState s = geometry::ForwardKinematics(p_.hand, q_touch, base);
  ev_.scene().SetHand(s);
  Verdict why = ev_.scene().CheckFinger(f, true);
  if (why == Rejection::kObjectPenetration && part == 0 && ev_.scene().penetrating_link() == fi.tip_link) {
    // The tip link's geometry sticks out of its sphere into the object (a pad behind a
    // rounded end): the finger backs out until its deepest part only touches.
    const Eigen::VectorXd q_sphere = q_touch;
    if (ev_.CloseOnto(f, base, q_sphere, &q_touch, &part)) {
      s = geometry::ForwardKinematics(p_.hand, q_touch, base);
      ev_.scene().SetHand(s);
      why = ev_.scene().CheckFinger(f, true);
    }
  }
  out->contact.part = part;
  if (!why && placed) why = ev_.scene().CheckPairs(f, *placed);
  if (!why) why = ev_.Physical(f, s, &out->contact);
  if (why) return why;
  out->q.resize(static_cast<int>(fi.own_dofs.size()));
  for (size_t k = 0; k < fi.own_dofs.size(); ++k) out->q[static_cast<int>(k)] = q_touch[fi.own_dofs[k]];
  return std::nullopt;
}

// GraspIt!'s auto-grasp, aimed: finger f's own joints move from q_rest so that its tip goes
// straight towards `target` (world; a point inside the object), by damped least squares within
// the joint limits, in steps no longer than the tip's clearance allows, until some part of the
// tip comes within kNear of the surface; then CloseOnto makes it touch and Settle checks it.
// Fingers aimed at points inside the object from around it push against one another.
Verdict CandidateSampler::Reach(int f, const Eigen::Isometry3d& base, const Eigen::VectorXd& q_rest,
                                const Eigen::Vector3d& target, const std::vector<bool>* placed, Placement* out) {
  const geometry::Finger& fi = p_.hand.fingers[f];
  const int m = static_cast<int>(fi.own_dofs.size());
  const Eigen::Isometry3d to_object = p_.start.inverse();
  ev_.scene().SetObject(p_.start);
  // [m]: near enough to close onto; the tip's step, at least and at most; the damping.
  constexpr double kNear = 0.002, kMinStep = 0.002, kMaxStep = 0.01, kDamping = 1e-2;
  constexpr int kIterations = 80;
  Eigen::VectorXd q = q_rest;
  double last_distance = std::numeric_limits<double>::infinity();
  int stalled = 0;
  for (int it = 0; it < kIterations; ++it) {
    const HandState s = geometry::ForwardKinematics(p_.hand, q, base);
    const Eigen::Vector3d tip = s.link_pose[fi.tip_link] * fi.tip_point;
    // The sphere's gap less the farthest the tip's other parts stand out of it: a lower bound
    // of the nearest part's gap, exact (Nearest) only when it is small.
    double gap = p_.object.surface->Touch(to_object * tip, fi.tip_radius).distance - tip_extent_[f];
    if (gap <= kNear) {
      gap = ev_.Nearest(f, s).contact.distance;
      if (gap <= kNear) {
        Eigen::VectorXd q_touch;
        int part = 0;
        if (!ev_.CloseOnto(f, base, q, &q_touch, &part)) return Rejection::kIkUnreachable;
        return Settle(f, base, q_touch, part, placed, out);
      }
    }
    const Eigen::Vector3d to_target = target - tip;
    const double distance = to_target.norm();
    // No nearer to the target for a few steps: the limits or the kinematics stop the finger.
    stalled = distance < last_distance - 1e-4 ? 0 : stalled + 1;
    if (stalled >= 3 || distance < 1e-6) break;
    last_distance = std::min(last_distance, distance);
    const Eigen::Vector3d v = to_target * (std::clamp(0.8 * gap, kMinStep, kMaxStep) / distance);
    const auto J = geometry::PointJacobian(p_.hand, s, fi.tip_link, tip);
    Eigen::Matrix3Xd Jf(3, m);
    for (int k = 0; k < m; ++k) Jf.col(k) = J.col(fi.own_dofs[k]);
    const Eigen::Matrix3d G = Jf * Jf.transpose() + kDamping * kDamping * Eigen::Matrix3d::Identity();
    const Eigen::VectorXd dq = Jf.transpose() * G.ldlt().solve(v);
    for (int k = 0; k < m; ++k) {
      const int d = fi.own_dofs[k];
      q[d] = std::clamp(q[d] + dq[k], p_.hand.dof(d).lower, p_.hand.dof(d).upper);
    }
  }
  return Rejection::kNoReachableSurface;
}

// Whether finger f of a fixed hand, placed at `pl`, can follow its contact along the whole
// trajectory on its own (IK at every waypoint from the previous one, its own checks with the
// object moved there): a fixed hand's fingers share no joint, so a grasp is followable only
// if each of its fingers is.
bool CandidateSampler::Follows(int f, const Placement& pl) {
  const geometry::Finger& fi = p_.hand.fingers[f];
  Eigen::VectorXd q = p_.hand.open_pose;
  for (size_t k = 0; k < fi.own_dofs.size(); ++k) q[fi.own_dofs[k]] = pl.q[static_cast<int>(k)];
  bool ok = true;
  for (int k = 1; k <= p_.task.steps && ok; ++k) {
    const Eigen::Isometry3d T = p_.task.PoseAt(p_.start, static_cast<double>(k) / p_.task.steps);
    const geometry::IkResult ik = ev_.TouchOne(p_.hand.base_pose, f, T * pl.contact.point,
                                               -(T.linear() * pl.contact.outward), q, pl.contact.part);
    ok = ik.reached;
    if (!ok) break;
    q = ik.q;
    ev_.scene().SetObject(T);
    ev_.scene().SetHand(geometry::ForwardKinematics(p_.hand, q, p_.hand.base_pose));
    ok = !ev_.scene().CheckFinger(f, true);
  }
  ev_.scene().SetObject(p_.start);
  return ok;
}

namespace {

// Candidates [begin, end) into `out`, on `threads` threads, until the time limit. *best: the
// best TVMMP so far, for the progress. Each thread makes its own sampler and destroys it: GLPK's
// problems must be freed on the thread that made them.
void SampleBatch(const GraspProblem& p, const PlacementLibrary* library, int threads, const RunClock& clock, int begin,
                 int end, double* best, SampleSet* out) {
  std::atomic<int> next{begin}, finished{begin};
  std::atomic<bool> out_of_time{false};
  std::atomic<double> first_valid{out->first_valid};
  std::mutex best_mutex;
  auto work = [&]() {
    CandidateSampler sampler(p, library);
    for (int i; (i = next.fetch_add(1)) < end;) {
      if (clock.OutOfTime()) {
        out_of_time = true;
        break;
      }
      out->candidates[i] = sampler.Sample(i, out->whole[i] != 0);
      if (!out->candidates[i].reject) {
        double expected = -1.0;
        first_valid.compare_exchange_strong(expected, clock.Elapsed());
        std::lock_guard<std::mutex> lock(best_mutex);
        *best = std::max(*best, out->candidates[i].tvmmp);
      }
      out->done[i] = 1;
      ++finished;
    }
  };
  Workers pool(threads, work);
  if (p.options.progress) {
    double last = 0.0;
    while (finished.load() < end && !out_of_time.load() && !pool.failed()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      const double e = clock.Elapsed();
      if (e > 1.0 && e - last >= 0.5) {
        last = e;
        std::lock_guard<std::mutex> lock(best_mutex);
        *p.options.progress << "plan-grasp: " << finished.load() << "/" << end << " candidates, best TVMMP "
                            << (*best >= 0 ? std::to_string(*best) : std::string("none yet")) << "\n"
                            << std::flush;
      }
    }
  }
  pool.Join();
  out->out_of_time = out_of_time.load();
  out->first_valid = first_valid.load();
}

// A free hand's share of whole-grasp proposals in a further batch: of the k
// (at most 16) best valid candidates so far, w were whole grasps; (w + 1) / (k + 2) (Laplace's
// rule), within [0.1, 0.9] so that neither kind stops. Counts only: the same for any thread count.
double WholeShare(const SampleSet& s) {
  std::vector<size_t> valid;
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    if (s.done[i] && !s.candidates[i].reject) valid.push_back(i);
  }
  std::stable_sort(valid.begin(), valid.end(),
                   [&](size_t a, size_t b) { return SortKey(s.candidates[a].tvmmp) > SortKey(s.candidates[b].tvmmp); });
  const size_t k = std::min<size_t>(16, valid.size());
  int w = 0;
  for (size_t r = 0; r < k; ++r) w += s.whole[valid[r]];
  return std::clamp((w + 1.0) / (static_cast<double>(k) + 2.0), 0.1, 0.9);
}

}  // namespace

SampleSet SampleCandidates(const GraspProblem& p, const PlacementLibrary* library, int threads, const RunClock& clock) {
  const SearchOptions& o = p.options.search;
  const int N = o.max_candidates;
  SampleSet out;
  double best = -1.0;
  // `count` more candidates after those sampled: a free hand's are whole grasps each with
  // probability `share`, drawn from a generator seeded by (seed, index) alone.
  auto append = [&](int count, double share) {
    const int begin = static_cast<int>(out.candidates.size()), end = begin + count;
    out.candidates.resize(end);
    out.done.resize(end, 0);
    out.whole.resize(end, 0);
    for (int i = begin; i < end; ++i) {
      std::mt19937_64 rng(Mix(Mix(p.options.seed ^ 0x77686f6c65ULL) ^ static_cast<std::uint64_t>(i)));
      out.whole[i] = p.free_hand && std::uniform_real_distribution<double>(0.0, 1.0)(rng) < share;
    }
    SampleBatch(p, library, threads, clock, begin, end, &best, &out);
  };
  const auto valid = [&]() {
    int n = 0;
    for (size_t i = 0; i < out.candidates.size(); ++i) n += out.done[i] && !out.candidates[i].reject;
    return n;
  };
  // max_candidates proposed finger by finger, then a free hand's whole_candidates proposed
  // whole (so that adding the second kind takes nothing from the first).
  append(N, 0.0);
  if (p.free_hand && !out.out_of_time) append(o.whole_candidates, 1.0);
  // Further batches of max_candidates while too few are valid, shared between the kinds by how
  // they did so far: decided on whole batches' counts, so that the run is the same for any
  // thread count.
  for (int batch = 1; batch <= o.extra_batches && !out.out_of_time && valid() < o.min_valid; ++batch)
    append(N, WholeShare(out));
  // Nothing valid yet, fingers that close around the object: the rescue batch, all whole.
  if (p.free_hand && p.fingers_stand() && o.rescue_candidates > 0 && !out.out_of_time && valid() == 0)
    append(o.rescue_candidates, 1.0);
  return out;
}

LibraryBuild BuildLibrary(const GraspProblem& p, int threads, const RunClock& clock) {
  const SearchOptions& o = p.options.search;
  const int F = static_cast<int>(p.hand.fingers.size());
  LibraryBuild out;
  out.library.assign(F, {});
  out.touched.assign(F, 0);
  // The budget is counted in attempts, not seconds, so the library (and the grasp) does not
  // depend on the machine's speed or the thread count; the run's time limit is only a cap.
  for (int round = 0; round < o.library_rounds && !clock.OutOfTime(); ++round) {
    std::vector<std::pair<int, int>> items;  // (finger, attempt)
    for (int f = 0; f < F; ++f) {
      if (static_cast<int>(out.library[f].size()) >= o.library_target) continue;
      for (int a = 0; a < o.library_round; ++a) items.emplace_back(f, round * o.library_round + a);
    }
    if (items.empty()) break;
    out.attempts += o.library_round;
    std::vector<Placement> slot(items.size());
    std::vector<char> ok(items.size(), 0);  // 1: touches; 2: and follows, and can be reached
    struct Thread {
      explicit Thread(const GraspProblem& q) : sampler(q, nullptr), approach(q) {}
      CandidateSampler sampler;
      ApproachPlanner approach;
    };
    ParallelFor(
        threads, static_cast<int>(items.size()), [&]() { return std::make_unique<Thread>(p); },
        [&](std::unique_ptr<Thread>& t, int k) {
          const int f = items[k].first;
          std::mt19937_64 rng(Mix(Mix(p.options.seed) ^ (static_cast<std::uint64_t>(f) << 40) ^
                                  static_cast<std::uint64_t>(items[k].second)));
          if (t->sampler.Place(f, p.hand.base_pose, p.hand.open_pose, rng, 1, &slot[k])) return;
          ok[k] = 1;
          if (!t->sampler.Follows(f, slot[k])) return;
          // Reachable from the open pose with the other fingers open (the approach moves the
          // fingers one at a time; a placement in a pocket of the joint space cut off by the
          // object is no use however well it scores). Each check is its own seeded trial, so
          // whether a placement passes does not depend on the checks made before it.
          Eigen::VectorXd goal = p.hand.open_pose;
          for (size_t i = 0; i < p.hand.fingers[f].own_dofs.size(); ++i)
            goal[p.hand.fingers[f].own_dofs[i]] = slot[k].q[static_cast<int>(i)];
          std::vector<Eigen::VectorXd> path;
          const int budget = p.options.approach.library_iterations;
          if (budget == 0 || t->approach.PlanFinger(f, p.hand.open_pose, p.hand.base_pose, goal, &path, budget,
                                                    1 + static_cast<std::uint64_t>(items[k].second))) {
            ok[k] = 2;
          }
        });
    for (size_t k = 0; k < items.size(); ++k) {
      if (ok[k]) ++out.touched[items[k].first];
      if (ok[k] == 2) out.library[items[k].first].push_back(slot[k]);
    }
  }
  return out;
}

}  // namespace tvmmp::planner

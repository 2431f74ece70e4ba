#include "ompl_space.h"

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

#include <algorithm>
#include <random>

namespace tvmmp::planner {

namespace ob = ompl::base;

ob::StateSpacePtr MakeSpace(const GraspProblem& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const int n = p.hand.num_dofs();
  auto joints = std::make_shared<ob::RealVectorStateSpace>(n);
  ob::RealVectorBounds jb(n);
  for (int i = 0; i < n; ++i) {
    jb.setLow(i, p.hand.dof(i).lower);
    jb.setHigh(i, std::max(p.hand.dof(i).upper, p.hand.dof(i).lower + 1e-9));
  }
  joints->setBounds(jb);
  if (!p.free_hand) return joints;
  auto se3 = std::make_shared<ob::SE3StateSpace>();
  ob::RealVectorBounds wb(3);
  for (int k = 0; k < 3; ++k) {
    wb.setLow(k, lo[k]);
    wb.setHigh(k, std::max(hi[k], lo[k] + 1e-9));
  }
  wb.setLow(2, std::max(wb.low[2], p.table_height));
  se3->setBounds(wb);
  auto space = std::make_shared<ob::CompoundStateSpace>();
  space->addSubspace(se3, 1.0);
  space->addSubspace(joints, 1.0);
  return space;
}

void ToState(const GraspProblem& p, const Eigen::Isometry3d& base, const Eigen::VectorXd& q, ob::State* s) {
  ob::RealVectorStateSpace::StateType* joints;
  if (p.free_hand) {
    auto* cs = s->as<ob::CompoundState>();
    auto* w = cs->as<ob::SE3StateSpace::StateType>(0);
    w->setXYZ(base.translation().x(), base.translation().y(), base.translation().z());
    const Eigen::Quaterniond r(base.linear());
    w->rotation().x = r.x();
    w->rotation().y = r.y();
    w->rotation().z = r.z();
    w->rotation().w = r.w();
    joints = cs->as<ob::RealVectorStateSpace::StateType>(1);
  } else {
    joints = s->as<ob::RealVectorStateSpace::StateType>();
  }
  for (int i = 0; i < q.size(); ++i) joints->values[i] = q[i];
}

void FromState(const GraspProblem& p, const ob::State* s, Eigen::Isometry3d* base, Eigen::VectorXd* q) {
  const ob::RealVectorStateSpace::StateType* joints;
  *base = p.hand.base_pose;
  if (p.free_hand) {
    const auto* cs = s->as<ob::CompoundState>();
    const auto* w = cs->as<ob::SE3StateSpace::StateType>(0);
    base->setIdentity();
    base->translation() << w->getX(), w->getY(), w->getZ();
    base->linear() = Eigen::Quaterniond(w->rotation().w, w->rotation().x, w->rotation().y, w->rotation().z)
                         .normalized()
                         .toRotationMatrix();
    joints = cs->as<ob::RealVectorStateSpace::StateType>(1);
  } else {
    joints = s->as<ob::RealVectorStateSpace::StateType>();
  }
  q->resize(p.hand.num_dofs());
  for (int i = 0; i < q->size(); ++i) (*q)[i] = joints->values[i];
}

namespace {

class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed) : ob::StateSampler(space), rng_(seed) {}
  void sampleUniform(ob::State* s) override { Fill(s, nullptr, 0.0); }
  void sampleUniformNear(ob::State* s, const ob::State* near, double d) override { Fill(s, near, d); }
  void sampleGaussian(ob::State* s, const ob::State* mean, double sd) override { Fill(s, mean, sd); }

 private:
  void Joints(const ob::RealVectorStateSpace* sp, ob::RealVectorStateSpace::StateType* x,
              const ob::RealVectorStateSpace::StateType* near, double d) {
    const ob::RealVectorBounds& b = sp->getBounds();
    for (unsigned i = 0; i < sp->getDimension(); ++i) {
      double lo = b.low[i], hi = b.high[i];
      if (near) {
        lo = std::max(lo, near->values[i] - d);
        hi = std::min(hi, near->values[i] + d);
      }
      x->values[i] = lo + u_(rng_) * (hi - lo);
    }
  }
  void Fill(ob::State* s, const ob::State* near, double d) {
    if (const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(space_)) {
      Joints(rv, s->as<ob::RealVectorStateSpace::StateType>(),
             near ? near->as<ob::RealVectorStateSpace::StateType>() : nullptr, d);
      return;
    }
    const auto* cs = space_->as<ob::CompoundStateSpace>();
    const auto* se3 = cs->getSubspace(0)->as<ob::SE3StateSpace>();
    auto* w = s->as<ob::CompoundState>()->as<ob::SE3StateSpace::StateType>(0);
    const ob::RealVectorBounds& b = se3->getBounds();
    w->setXYZ(b.low[0] + u_(rng_) * (b.high[0] - b.low[0]), b.low[1] + u_(rng_) * (b.high[1] - b.low[1]),
              b.low[2] + u_(rng_) * (b.high[2] - b.low[2]));
    Eigen::Quaterniond q(n_(rng_), n_(rng_), n_(rng_), n_(rng_));
    q.normalize();
    w->rotation().x = q.x();
    w->rotation().y = q.y();
    w->rotation().z = q.z();
    w->rotation().w = q.w();
    Joints(cs->getSubspace(1)->as<ob::RealVectorStateSpace>(),
           s->as<ob::CompoundState>()->as<ob::RealVectorStateSpace::StateType>(1), nullptr, d);
  }
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  std::normal_distribution<double> n_{0.0, 1.0};
};

}  // namespace

std::shared_ptr<ob::StateSampler> MakeSeededSampler(const ob::StateSpace* space, std::uint64_t seed) {
  return std::make_shared<SeededSampler>(space, seed);
}

HandValidityChecker::HandValidityChecker(const ob::SpaceInformationPtr& si, const GraspProblem& p, Mode mode)
    : ob::StateValidityChecker(si),
      p_(p),
      mode_(mode),
      scene_(std::make_unique<Scene>(p.hand, p.object, p.table_height, p.options.contact.band,
                                     p.options.contact.link_clearance)),
      rest_(p.hand.open_pose),
      base_(p.hand.base_pose) {
  scene_->SetObject(p.start);
}

void HandValidityChecker::SetFinger(int f, const Eigen::VectorXd& rest, const Eigen::Isometry3d& base) {
  finger_ = f;
  rest_ = rest;
  base_ = base;
}

bool HandValidityChecker::isValid(const ob::State* s) const {
  Eigen::Isometry3d base = base_;
  Eigen::VectorXd q = rest_;
  if (mode_ == Mode::kFinger) {
    const std::vector<int>& dofs = p_.hand.fingers[finger_].own_dofs;
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    for (size_t k = 0; k < dofs.size(); ++k) q[dofs[k]] = v->values[k];
  } else {
    FromState(p_, s, &base, &q);
  }
  scene_->SetHand(geometry::ForwardKinematics(p_.hand, q, base));
  detail_.clear();
  switch (mode_) {
    case Mode::kGrasp:
      last_ = scene_->Check(std::vector<bool>(p_.hand.fingers.size(), true), &detail_);
      break;
    case Mode::kFree:
      last_ = scene_->Check(std::vector<bool>(p_.hand.fingers.size(), false), &detail_);
      if (!last_) last_ = scene_->Clear(-1, &detail_);
      break;
    case Mode::kFinger:
      last_ = scene_->CheckMoving(finger_, &detail_);
      break;
  }
  return !last_;
}

}  // namespace tvmmp::planner

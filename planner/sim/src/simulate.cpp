#include "tvmmp/sim/simulate.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include "servo_targets.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/tip.h"
#include "tvmmp/planner/scoped_setting.h"
#include "tvmmp/planner/servo.h"

namespace tvmmp::sim {

namespace {

using geometry::Hand;
using planner::PlanResult;

// MuJoCo reports through two process-wide hooks; by default they print, write MUJOCO_LOG.TXT
// into the working directory and, for errors, exit the process. While a simulation runs these
// keep the last warning of the calling thread and turn an error into tvmmp::Error; the caller's
// hooks are put back when the last concurrent simulation ends.
thread_local std::string last_warning;
void OnMujocoWarning(const char* msg) { last_warning = msg; }
void OnMujocoError(const char* msg) { throw Error(std::string("simulation: MuJoCo: ") + msg); }
struct MujocoHooks {
  using Value = std::pair<void (*)(const char*), void (*)(const char*)>;  // warning, error
  static Value Get() { return {mju_user_warning, mju_user_error}; }
  static void Set(Value v) {
    mju_user_warning = v.first;
    mju_user_error = v.second;
  }
};
using ScopedMujocoHooks = planner::ScopedSetting<MujocoHooks>;

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

ModelPtr Compile(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "grasp.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    throw Error("simulation: the model does not fit MuJoCo's virtual file system");
  }
  std::memcpy(vfs->filedata[0], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!m) throw Error(std::string("simulation: MuJoCo rejected the model: ") + error);
  return ModelPtr(m);
}

double Angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

Eigen::Isometry3d Lerp(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double u) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = (1 - u) * a.translation() + u * b.translation();
  T.linear() = Eigen::Quaterniond(a.linear()).slerp(u, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  return T;
}

// The running simulation of one grasp: MuJoCo's model and data, the index maps between the
// project's hand and MuJoCo's, and the servo.
class Simulation {
 public:
  Simulation(const Hand& hand, const planner::ObjectModel& object, const PlanResult& plan, const SimOptions& o)
      : hand_(hand), object_(object), plan_(plan), o_(o) {
    const MjcfModel mjcf = BuildMjcf(hand, object, plan.object_mass, o.friction_scale * plan.friction,
                                     plan.table_height, o.model, o.object_geometry.get());
    convex_ = mjcf.object_convex;
    pieces_ = mjcf.object_pieces;
    notes_ = mjcf.notes;
    m_ = Compile(mjcf.xml);
    d_.reset(mj_makeData(m_.get()));
    const int n = hand.num_dofs();
    for (int i = 0; i < n; ++i) {
      const std::string& name = hand.dof(i).name;
      const int j = mj_name2id(m_.get(), mjOBJ_JOINT, ("joint:" + name).c_str());
      const int a = mj_name2id(m_.get(), mjOBJ_ACTUATOR, ("motor:" + name).c_str());
      if (j < 0 || a < 0) throw Error("simulation: joint '" + name + "' is missing from the MuJoCo model");
      qadr_.push_back(m_->jnt_qposadr[j]);
      vadr_.push_back(m_->jnt_dofadr[j]);
      act_.push_back(a);
    }
    // Coupled joints: their MuJoCo joints follow the actuated ones through joint equalities.
    for (const geometry::HandJoint& J : hand.joints) {
      if (J.mimic.empty() || J.dof < 0) continue;
      const int j = mj_name2id(m_.get(), mjOBJ_JOINT, ("joint:" + J.name).c_str());
      if (j < 0) throw Error("simulation: coupled joint '" + J.name + "' is missing from the MuJoCo model");
      coupled_.push_back({J.dof, m_->jnt_qposadr[j], m_->jnt_dofadr[j], J.multiplier, J.offset});
    }
    object_body_ = mj_name2id(m_.get(), mjOBJ_BODY, "object");
    const int oj = mj_name2id(m_.get(), mjOBJ_JOINT, "object");
    object_qadr_ = m_->jnt_qposadr[oj];
    table_ = mj_name2id(m_.get(), mjOBJ_GEOM, "table");
    root_body_ = mj_name2id(m_.get(), mjOBJ_BODY, ("link:" + hand.links[0].name).c_str());
    const int target = mj_name2id(m_.get(), mjOBJ_BODY, "wrist_target");
    mocap_ = target >= 0 ? m_->body_mocapid[target] : -1;
    if (mocap_ >= 0) {
      const int wj = mj_name2id(m_.get(), mjOBJ_JOINT, "wrist");
      wrist_qadr_ = m_->jnt_qposadr[wj];
      wrist_vadr_ = m_->jnt_dofadr[wj];
    }
    geom_link_.assign(m_->ngeom, -1);
    for (size_t l = 0; l < hand.links.size(); ++l) {
      for (size_t k = 0; k < hand.links[l].collision.size(); ++k) {
        const int g =
            mj_name2id(m_.get(), mjOBJ_GEOM, ("geom:" + hand.links[l].name + ":" + std::to_string(k)).c_str());
        if (g >= 0) geom_link_[g] = static_cast<int>(l);
      }
    }
    tip_finger_.assign(hand.links.size(), -1);
    for (size_t f = 0; f < hand.fingers.size(); ++f) tip_finger_[hand.fingers[f].tip_link] = static_cast<int>(f);
    for (int i = 0; i < n; ++i) {
      double tau = 0.0, speed = 0.0;
      for (int q = 0; q < 4; ++q) {
        for (const Vector2d& v : hand.dof(i).range.polygon(static_cast<Quadrant>(q))) {
          tau = std::max(tau, v.x());
          speed = std::max(speed, v.y());
        }
      }
      tau_max_.push_back(tau);
      speed_max_.push_back(speed);
    }
  }

  mjModel* m() { return m_.get(); }
  mjData* d() { return d_.get(); }

  // The planned start: the hand at (q, base) (the grasp by default), the object resting at its
  // pose, everything at rest.
  void SetStart() { SetStart(plan_.q, plan_.base); }
  void SetStart(const Eigen::VectorXd& q, const Eigen::Isometry3d& base) {
    mj_resetData(m_.get(), d_.get());
    for (int i = 0; i < hand_.num_dofs(); ++i) d_->qpos[qadr_[i]] = q[i];
    for (const Coupled& c : coupled_) d_->qpos[c.qadr] = c.multiplier * q[c.dof] + c.offset;
    SetPose(object_qadr_, plan_.object_pose);
    if (mocap_ >= 0) {
      SetMocap(base);
      SetPose(wrist_qadr_, base);
    }
    mj_forward(m_.get(), d_.get());
  }

  void SetMocap(const Eigen::Isometry3d& T) {
    const Eigen::Quaterniond q(T.linear());
    for (int k = 0; k < 3; ++k) d_->mocap_pos[3 * mocap_ + k] = T.translation()[k];
    d_->mocap_quat[4 * mocap_] = q.w();
    d_->mocap_quat[4 * mocap_ + 1] = q.x();
    d_->mocap_quat[4 * mocap_ + 2] = q.y();
    d_->mocap_quat[4 * mocap_ + 3] = q.z();
  }

  void SetPose(int adr, const Eigen::Isometry3d& T) {
    const Eigen::Quaterniond q(T.linear());
    for (int k = 0; k < 3; ++k) d_->qpos[adr + k] = T.translation()[k];
    d_->qpos[adr + 3] = q.w();
    d_->qpos[adr + 4] = q.x();
    d_->qpos[adr + 5] = q.y();
    d_->qpos[adr + 6] = q.z();
  }

  // A body's pose in the world.
  Eigen::Isometry3d BodyPose(int body) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const mjtNum* p = d_->xpos + 3 * body;
    const mjtNum* q = d_->xquat + 4 * body;
    T.translation() << p[0], p[1], p[2];
    T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    return T;
  }

  Eigen::Isometry3d ObjectPose() const { return BodyPose(object_body_); }

  Eigen::VectorXd Q() const {
    Eigen::VectorXd q(hand_.num_dofs());
    for (int i = 0; i < q.size(); ++i) q[i] = d_->qpos[qadr_[i]];
    return q;
  }

  Eigen::Isometry3d Base() const { return mocap_ < 0 ? hand_.base_pose : BodyPose(root_body_); }

  // Servo gains from the joints' torque limits and their inertias at the present state.
  void SetGains() {
    std::vector<mjtNum> M(static_cast<size_t>(m_->nv) * m_->nv);
    mj_fullM(m_.get(), M.data(), d_->qM);
    kp_.resize(hand_.num_dofs());
    kd_.resize(hand_.num_dofs());
    for (int i = 0; i < hand_.num_dofs(); ++i) {
      // The stiffness the plan's squeeze targets assume (the hand's when the plan gives none).
      const double k =
          plan_.servo_stiffness.size() == hand_.num_dofs() ? plan_.servo_stiffness[i] : hand_.ServoStiffness(i);
      kp_[i] = o_.servo_scale * k;
      const double inertia = M[static_cast<size_t>(vadr_[i]) * m_->nv + vadr_[i]];
      kd_[i] = 2.0 * o_.servo_damping_ratio * std::sqrt(kp_[i] * inertia);
    }
  }

  // One control step and one MuJoCo step towards (q_ref, qdot_ref), with the feedforward
  // torques tau_ff.
  void Step(const Eigen::VectorXd& q_ref, const Eigen::VectorXd& qdot_ref, const Eigen::VectorXd& tau_ff) {
    // A plain position servo has no gravity compensation: its targets include K^-1 g.
    const bool compensate = o_.gravity_compensation && o_.controller == Controller::kForce;
    const Eigen::VectorXd bias = compensate ? Bias() : Eigen::VectorXd();
    for (int i = 0; i < hand_.num_dofs(); ++i) {
      const double q = d_->qpos[qadr_[i]], v = d_->qvel[vadr_[i]];
      double tau = kp_[i] * (q_ref[i] - q) + kd_[i] * (qdot_ref[i] - v) + tau_ff[i];
      if (compensate) tau += bias[i];
      const OperatingRange& r = hand_.dof(i).range;
      tau = std::clamp(tau, -TorqueLimit(r, false, v), TorqueLimit(r, true, v));
      d_->ctrl[act_[i]] = tau;
    }
    // The arm holds the hand up: the wrist's free joint gets its gravity (and Coriolis) forces.
    if (mocap_ >= 0) {
      for (int k = 0; k < 6; ++k) d_->qfrc_applied[wrist_vadr_ + k] = d_->qfrc_bias[wrist_vadr_ + k];
    }
    mj_step(m_.get(), d_.get());
    for (int c = 0; c < d_->ncon; ++c) {
      const mjContact& k = d_->contact[c];
      const bool obj1 = m_->geom_bodyid[k.geom1] == object_body_, obj2 = m_->geom_bodyid[k.geom2] == object_body_;
      const int other = obj1 ? k.geom2 : k.geom1;
      if ((obj1 || obj2) && geom_link_[other] >= 0) max_penetration_ = std::max(max_penetration_, -k.dist);
    }
  }

  bool Unstable() const {
    return d_->warning[mjWARN_BADQACC].number > 0 || d_->warning[mjWARN_BADQPOS].number > 0 ||
           d_->warning[mjWARN_CONTACTFULL].number > 0 || d_->warning[mjWARN_CNSTRFULL].number > 0;
  }

  // Whether the object touches the table (as built) or not.
  void SetTable(bool present) {
    if (saved_object_conaffinity_.empty()) {
      saved_table_conaffinity_ = m_->geom_conaffinity[table_];
      for (int g = 0; g < m_->ngeom; ++g) saved_object_conaffinity_.push_back(m_->geom_conaffinity[g]);
    }
    m_->geom_conaffinity[table_] =
        present ? saved_table_conaffinity_ : (saved_table_conaffinity_ & ~(kObjectBit | kSupportBit));
    for (int g = 0; g < m_->ngeom; ++g) {
      if (m_->geom_bodyid[g] != object_body_) continue;
      m_->geom_conaffinity[g] = present ? saved_object_conaffinity_[g] : (saved_object_conaffinity_[g] & ~kTableBit);
    }
  }

  // An external wrench [f; m about the object's origin] on the object (world frame).
  void SetWrench(const Eigen::Matrix<double, 6, 1>& w) {
    const Eigen::Vector3d p_O(d_->xpos[3 * object_body_], d_->xpos[3 * object_body_ + 1],
                              d_->xpos[3 * object_body_ + 2]);
    const Eigen::Vector3d p_C(d_->xipos[3 * object_body_], d_->xipos[3 * object_body_ + 1],
                              d_->xipos[3 * object_body_ + 2]);
    const Eigen::Vector3d f = w.head<3>(),
                          m_C = w.tail<3>() + (p_O - p_C).cross(f);  // MuJoCo applies it at the centre of mass
    for (int k = 0; k < 3; ++k) {
      d_->xfrc_applied[6 * object_body_ + k] = f[k];
      d_->xfrc_applied[6 * object_body_ + 3 + k] = m_C[k];
    }
  }

  // Fingers touching the object with their tip links, and other links touching it.
  void Touching(std::vector<std::string>* fingers, std::vector<std::string>* others) const {
    std::set<int> tips, links;
    for (int c = 0; c < d_->ncon; ++c) {
      const mjContact& k = d_->contact[c];
      const bool obj1 = m_->geom_bodyid[k.geom1] == object_body_, obj2 = m_->geom_bodyid[k.geom2] == object_body_;
      if (obj1 == obj2) continue;
      const int l = geom_link_[obj1 ? k.geom2 : k.geom1];
      if (l < 0) continue;
      if (tip_finger_[l] >= 0) {
        tips.insert(tip_finger_[l]);
      } else {
        links.insert(l);
      }
    }
    fingers->clear();
    others->clear();
    for (int f : tips) fingers->push_back(hand_.fingers[f].name);
    for (int l : links) others->push_back(hand_.links[l].name);
  }

  // MuJoCo's distance from every finger's tip link to the object at the present state, within
  // `range` [m] (+inf beyond): the contacts of the tip geoms with a margin and an equal gap,
  // which MuJoCo detects but does not make active.
  std::vector<double> TipGaps(double range) {
    std::vector<std::pair<int, std::pair<double, double>>> saved;
    for (int g = 0; g < m_->ngeom; ++g) {
      const int l = geom_link_[g];
      if (l < 0 || tip_finger_[l] < 0) continue;
      saved.push_back({g, {m_->geom_margin[g], m_->geom_gap[g]}});
      m_->geom_margin[g] = range;
      m_->geom_gap[g] = range;
    }
    mj_forward(m_.get(), d_.get());
    std::vector<double> gap(hand_.fingers.size(), std::numeric_limits<double>::infinity());
    for (int k = 0; k < d_->ncon; ++k) {
      const mjContact& con = d_->contact[k];
      const bool obj1 = m_->geom_bodyid[con.geom1] == object_body_, obj2 = m_->geom_bodyid[con.geom2] == object_body_;
      if (obj1 == obj2) continue;
      const int l = geom_link_[obj1 ? con.geom2 : con.geom1];
      if (l >= 0 && tip_finger_[l] >= 0)
        gap[tip_finger_[l]] = std::min(gap[tip_finger_[l]], static_cast<double>(con.dist));
    }
    for (const auto& s : saved) {
      m_->geom_margin[s.first] = s.second.first;
      m_->geom_gap[s.first] = s.second.second;
    }
    mj_forward(m_.get(), d_.get());
    return gap;
  }

  // The exact distance of every fingertip (the nearest part of its TipModel) to the object at
  // the present state [m].
  std::vector<double> ExactGaps(const std::vector<geometry::TipModel>& tips) const {
    const geometry::HandState s = geometry::ForwardKinematics(hand_, Q(), Base());
    const Eigen::Isometry3d to_object = ObjectPose().inverse();
    std::vector<double> out;
    for (size_t f = 0; f < hand_.fingers.size(); ++f) {
      out.push_back(geometry::NearestPart(tips[f], *object_.surface, to_object * s.link_pose[hand_.fingers[f].tip_link])
                        .contact.distance);
    }
    return out;
  }

  const std::vector<double>& speed_max() const { return speed_max_; }
  const std::vector<double>& tau_max() const { return tau_max_; }
  // The hand's gravity torques now (MuJoCo's bias forces of the hand's dofs).
  Eigen::VectorXd Bias() const {
    Eigen::VectorXd g(hand_.num_dofs());
    for (int i = 0; i < g.size(); ++i) g[i] = d_->qfrc_bias[vadr_[i]];
    // An actuator also carries the joints coupled to it: M^T of the joint torques (metric/spec.md section 8).
    for (const Coupled& c : coupled_) g[c.dof] += c.multiplier * d_->qfrc_bias[c.vadr];
    return g;
  }
  double max_penetration() const { return max_penetration_; }
  bool convex() const { return convex_; }
  int pieces() const { return pieces_; }
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  const Hand& hand_;
  const planner::ObjectModel& object_;
  const PlanResult& plan_;
  const SimOptions& o_;
  ModelPtr m_;
  DataPtr d_;
  std::vector<int> qadr_, vadr_, act_, geom_link_, tip_finger_;
  struct Coupled {
    int dof, qadr, vadr;
    double multiplier, offset;
  };
  std::vector<Coupled> coupled_;
  int object_body_ = -1, object_qadr_ = -1, table_ = -1, mocap_ = -1, root_body_ = -1, wrist_qadr_ = -1,
      wrist_vadr_ = -1;
  std::vector<double> tau_max_, speed_max_;
  Eigen::VectorXd kp_, kd_;
  int saved_table_conaffinity_ = 0;
  std::vector<int> saved_object_conaffinity_;
  double max_penetration_ = 0.0;
  bool convex_ = true;
  int pieces_ = 1;
  std::vector<std::string> notes_;
};

// The plan's sizes against the hand and the task; Error otherwise.
void CheckPlan(const Hand& hand, const planner::Task& task, const PlanResult& plan) {
  if (!plan.ok()) throw Error("simulation: the plan has no grasp (" + plan.reason + ")");
  if (plan.q.size() != hand.num_dofs()) {
    throw Error("simulation: the plan has " + std::to_string(plan.q.size()) + " joint values, hand '" + hand.name +
                "' has " + std::to_string(hand.num_dofs()) + " joints");
  }
  if (task.steps > 0 && static_cast<int>(plan.profile.size()) != task.steps + 1) {
    throw Error("simulation: the plan's trajectory has " + std::to_string(plan.profile.size()) + " waypoints, task '" +
                task.name + "' has " + std::to_string(task.steps + 1));
  }
  for (const planner::ProfilePoint& w : plan.profile) {
    if (w.q.size() != hand.num_dofs() || (w.squeeze.size() > 0 && w.squeeze.size() != hand.num_dofs()))
      throw Error("simulation: a trajectory waypoint has the wrong number of joint values");
  }
  for (const Eigen::VectorXd* v : {&plan.squeeze, &plan.servo_stiffness}) {
    if (v->size() > 0 && v->size() != hand.num_dofs())
      throw Error("simulation: the plan's squeeze targets or servo stiffness have the wrong number of joints");
  }
  if (plan.servo_stiffness.size() > 0 && !(plan.servo_stiffness.array() > 0).all())
    throw Error("simulation: the plan's servo stiffness must be positive");
  for (const Eigen::VectorXd& a : plan.approach_path) {
    if (a.size() != hand.num_dofs())
      throw Error("simulation: an approach waypoint has the wrong number of joint values");
  }
}

// The largest difference between MuJoCo's tip-object distance and the exact one, over the tips
// within `range` of the object (NaN for none).
double ContactModelError(const std::vector<double>& mj_gap, const std::vector<double>& exact_gap, double range) {
  double error = std::numeric_limits<double>::quiet_NaN();
  for (size_t f = 0; f < mj_gap.size(); ++f) {
    if (!std::isfinite(mj_gap[f]) || exact_gap[f] > range) continue;
    const double e = std::abs(mj_gap[f] - exact_gap[f]);
    if (!(e <= error)) error = e;
  }
  return error;
}

// A phase's references at time t since its start: the joints' positions, velocities and
// feed-forward torques, and the object's planned pose (for a phase that tracks it).
struct Reference {
  Eigen::VectorXd q, qd, tau;
  Eigen::Isometry3d planned;
};
using ReferenceAt = std::function<void(double t, Reference* r)>;

// The phases of one simulation, each appended to the report; the first that fails gives its
// reason.
class PhaseRunner {
 public:
  PhaseRunner(Simulation* sim, const SimOptions& o, const PlanResult& plan, SimReport* rep)
      : sim_(*sim), o_(o), plan_(plan), rep_(*rep), zero_(Eigen::VectorXd::Zero(plan.q.size())) {}

  // Runs `ref` for `duration` [s], the table present or not; passes while the object stays within
  // `tolerance` [m] (and the rotation limit) of where the phase started, or of its planned pose
  // when `tracking`.
  bool Run(const std::string& name, double duration, bool table, const ReferenceAt& ref, double tolerance,
           bool tracking) {
    PhaseResult ph;
    ph.name = name;
    sim_.SetTable(table);
    const int index = static_cast<int>(rep_.phases.size());
    const double dt = sim_.m()->opt.timestep;
    Reference r{plan_.q, zero_, zero_, sim_.ObjectPose()};
    const Eigen::Isometry3d reference = r.planned;
    const int steps = static_cast<int>(std::ceil(duration / dt - 1e-9));
    for (int k = 0; k < steps; ++k) {
      const double t = k * dt;
      ref(t, &r);
      sim_.Step(r.q, r.qd, r.tau);
      const Eigen::Isometry3d T = sim_.ObjectPose();
      const Eigen::Isometry3d& against = tracking ? r.planned : reference;
      const double e = (T.translation() - against.translation()).norm(), a = Angle(T.linear(), against.linear());
      ph.displacement = std::max(ph.displacement, e);
      ph.rotation = std::max(ph.rotation, a);
      ph.final_displacement = e;
      if (k % 10 == 0) rep_.series.push_back({t, index, e});
      ph.duration = t + dt;
      if (sim_.Unstable()) {
        ph.why = "the simulation became unstable (MuJoCo: " + last_warning + ")";
        break;
      }
      if (e > o_.fall_distance) break;
    }
    if (ph.why.empty()) ph.why = Verdict(ph, tolerance);
    ph.passed = ph.why.empty();
    rep_.simulated_seconds += ph.duration;
    rep_.phases.push_back(ph);
    sim_.SetWrench(Eigen::Matrix<double, 6, 1>::Zero());
    if (!ph.passed && rep_.reason.empty()) rep_.reason = ph.name + ": " + ph.why;
    return ph.passed;
  }

  const Eigen::VectorXd& zero() const { return zero_; }

 private:
  std::string Verdict(const PhaseResult& ph, double tolerance) const {
    char buf[200];
    if (ph.displacement > tolerance) {
      std::snprintf(buf, sizeof(buf), "the object moved %.4f m (more than %.4f m)%s", ph.displacement, tolerance,
                    ph.displacement > o_.fall_distance ? ": it fell" : "");
      return buf;
    }
    if (ph.rotation > o_.max_rotation) {
      std::snprintf(buf, sizeof(buf), "the object turned %.3f rad (more than %.3f rad)", ph.rotation, o_.max_rotation);
      return buf;
    }
    return "";
  }

  Simulation& sim_;
  const SimOptions& o_;
  const PlanResult& plan_;
  SimReport& rep_;
  const Eigen::VectorXd zero_;
};

// Where a piecewise-linear schedule through `times` is at t: the segment k and the fraction u
// along it.
void Segment(const std::vector<double>& times, double t, size_t* k, double* u) {
  *k = 0;
  while (*k + 2 < times.size() && t >= times[*k + 1]) ++*k;
  *u = std::clamp((t - times[*k]) / (times[*k + 1] - times[*k]), 0.0, 1.0);
}

// kPosition with an approach path: from the pre-grasp along the planned path to the grasp, the
// object resting on the table, which must not be pushed away. Each segment takes as long as its
// slowest joint or the wrist needs at the options' speeds.
void Approach(const Hand& hand, const PlanResult& plan, const SimOptions& o, Simulation* sim, PhaseRunner* phases) {
  const std::vector<Eigen::VectorXd>& path = plan.approach_path;
  const bool free_hand = hand.mount == geometry::Mount::kFree;
  auto wrist = [&](size_t k) { return free_hand && k < plan.approach_base.size() ? plan.approach_base[k] : plan.base; };
  std::vector<double> times = {0.0};
  for (size_t k = 1; k < path.size(); ++k) {
    double seg = 0.05;
    for (int i = 0; i < hand.num_dofs(); ++i) {
      const double vmax = std::min(o.approach_joint_speed, o.speed_fraction * sim->speed_max()[i]);
      if (vmax > 0) seg = std::max(seg, std::abs(path[k][i] - path[k - 1][i]) / vmax);
    }
    const Eigen::Isometry3d a = wrist(k - 1), b = wrist(k);
    seg = std::max(seg, (b.translation() - a.translation()).norm() / o.approach_speed);
    seg = std::max(seg, Angle(a.linear(), b.linear()) / o.approach_turn_rate);
    times.push_back(times.back() + seg);
  }
  sim->SetStart(path.front(), wrist(0));
  const double total = times.back();
  const Eigen::VectorXd& zero = phases->zero();
  phases->Run(
      "approach", total + o.settle_time, true,
      [&](double t, Reference* r) {
        r->tau = zero;
        if (path.size() == 1) {
          r->q = path.front();
          r->qd = zero;
          return;
        }
        size_t k;
        double u;
        Segment(times, t, &k, &u);
        r->q = path[k] + u * (path[k + 1] - path[k]);
        r->qd = t < total ? Eigen::VectorXd((path[k + 1] - path[k]) / (times[k + 1] - times[k])) : zero;
        if (free_hand) sim->SetMocap(Lerp(wrist(k), wrist(k + 1), u));
      },
      o.max_displacement, false);
}

// The hold (the table removed), then the disturbances: every REFS vertex beyond the weight as
// an external wrench (the simulation's gravity acts at the centre of mass: only what is beyond
// the weight is applied). Each from the grasped state (`restart`), the servos at the grasp.
void HoldAndDisturb(const planner::ObjectModel& object, const planner::Task& task, const PlanResult& plan,
                    const SimOptions& o, const Eigen::VectorXd& q_grasp, const Eigen::VectorXd& tau_grasp,
                    const std::function<void()>& restart, Simulation* sim, PhaseRunner* phases) {
  const Eigen::VectorXd& zero = phases->zero();
  auto hold_still = [&](double, Reference* r) {
    r->q = q_grasp;
    r->qd = zero;
    r->tau = tau_grasp;
  };
  restart();
  phases->Run("hold", o.hold_time, false, hold_still, o.max_displacement, false);
  const Eigen::Vector3d com = plan.object_pose.linear() * object.properties.center_of_mass;
  const std::vector<VectorXd> refs = task.Refs(plan.object_mass, com);
  const VectorXd weight = task.weight ? VectorXd(planner::WeightWrench(plan.object_mass, com)) : VectorXd::Zero(6);
  for (size_t k = 0; k < refs.size(); ++k) {
    const Eigen::Matrix<double, 6, 1> w = refs[k] - weight;
    if (w.norm() == 0.0) continue;
    restart();
    const double ramp = std::min(0.2, 0.5 * o.disturbance_time);
    phases->Run(
        "disturbance " + std::to_string(k), o.disturbance_time, false,
        [&](double t, Reference* r) {
          hold_still(t, r);
          sim->SetWrench(std::min(1.0, t / ramp) * w);
        },
        o.max_displacement, false);
  }
}

// The planned trajectory from the grasped state on the table, each segment as long as its
// slowest joint needs (at speed_fraction of its top speed), min_task_time at least in all.
void Track(const Hand& hand, const ServoTargets& targets, const SimOptions& o, Simulation* sim, PhaseRunner* phases,
           SimReport* rep) {
  const std::vector<planner::ProfilePoint>& wp = targets.waypoints;
  const std::vector<Eigen::VectorXd>&refq = targets.q, &hold = targets.tau;
  const bool free_hand = hand.mount == geometry::Mount::kFree;
  std::vector<double> times = {0.0};
  for (size_t k = 1; k < wp.size(); ++k) {
    double seg = o.min_task_time / static_cast<double>(wp.size() - 1);
    for (int i = 0; i < hand.num_dofs(); ++i) {
      const double vmax = o.speed_fraction * sim->speed_max()[i];
      if (vmax > 0) seg = std::max(seg, std::abs(refq[k][i] - refq[k - 1][i]) / vmax);
    }
    times.push_back(times.back() + seg);
  }
  const double total = times.back();
  const Eigen::VectorXd& zero = phases->zero();
  phases->Run(
      "task", total + o.end_time, true,
      [&](double t, Reference* r) {
        size_t k;
        double u;
        Segment(times, t, &k, &u);
        r->q = refq[k] + u * (refq[k + 1] - refq[k]);
        r->tau = hold[k] + u * (hold[k + 1] - hold[k]);
        r->qd = t < total ? Eigen::VectorXd((refq[k + 1] - refq[k]) / (times[k + 1] - times[k])) : zero;
        r->planned = Lerp(wp[k].object_pose, wp[k + 1].object_pose, u);
        if (free_hand) sim->SetMocap(Lerp(wp[k].base, wp[k + 1].base, u));
      },
      o.max_tracking_error, true);
  rep->tracking_error = rep->phases.back().displacement;
  rep->tracking_rotation = rep->phases.back().rotation;
}

}  // namespace

const char* ToString(Controller c) { return c == Controller::kForce ? "force" : "position"; }

bool SimOptions::IsValid(std::string* why) const {
  const std::pair<double, const char*> positives[] = {{model.timestep, "timestep"},
                                                      {model.contact_timeconst, "contact time constant"},
                                                      {servo_scale, "servo stiffness scale"},
                                                      {approach_speed, "approach speed"},
                                                      {approach_turn_rate, "approach turn rate"},
                                                      {approach_joint_speed, "approach joint speed"},
                                                      {friction_scale, "friction scale"},
                                                      {max_displacement, "max displacement"},
                                                      {max_rotation, "max rotation"},
                                                      {max_tracking_error, "max tracking error"}};
  for (const auto& [v, name] : positives) {
    if (!(v > 0) || !std::isfinite(v)) {
      *why = std::string(name) + " " + std::to_string(v) + " must be positive";
      return false;
    }
  }
  if (!(force_budget > 0 && force_budget <= 1)) {
    *why = "force budget must be in (0, 1]";
    return false;
  }
  if (close_time <= 0 || settle_time < 0 || hold_time <= 0 || disturbance_time <= 0 || end_time < 0 ||
      min_task_time <= 0 || !(speed_fraction > 0)) {
    *why = "the phase durations must be positive";
    return false;
  }
  return true;
}

SimReport SimulateGrasp(const Hand& hand, const planner::ObjectModel& object, const planner::Task& task,
                        const PlanResult& plan, const SimOptions& o) {
  const ScopedMujocoHooks hooks({OnMujocoWarning, OnMujocoError});
  const auto wall0 = std::chrono::steady_clock::now();
  std::string why;
  if (!o.IsValid(&why)) throw Error("simulation: " + why);
  CheckPlan(hand, task, plan);
  Simulation sim(hand, object, plan, o);
  SimReport rep;
  rep.object_convex = sim.convex();
  rep.object_pieces = sim.pieces();
  rep.notes = sim.notes();
  sim.SetStart();
  // How far each tip is from the object in MuJoCo's geometry (its collision shapes, not the
  // planner's tip spheres), and how far that is from the exact distance.
  const double range = 3e-3;
  const std::vector<geometry::TipModel> tips = geometry::TipModels(hand);
  const std::vector<double> mj_gap = sim.TipGaps(range);
  rep.contact_model_error = ContactModelError(mj_gap, sim.ExactGaps(tips), range);
  sim.SetGains();
  const ServoTargets targets =
      Targets(hand, object, task, plan, o, tips, mj_gap, sim.tau_max(), sim.Bias(), &rep.notes);
  const Eigen::VectorXd q_grasp = targets.q.front(), tau_grasp = targets.tau.front();
  PhaseRunner phases(&sim, o, plan, &rep);
  const Eigen::VectorXd& zero = phases.zero();

  if (o.controller == Controller::kPosition && o.approach && !plan.approach_path.empty())
    Approach(hand, plan, o, &sim, &phases);
  // Grasp: close onto the resting object and settle (kPosition: from the grasp to the squeeze
  // targets).
  phases.Run(
      "grasp", o.close_time + o.settle_time, true,
      [&](double t, Reference* r) {
        const double u = std::min(1.0, t / o.close_time);
        r->q = plan.q + u * (q_grasp - plan.q);
        r->qd = t < o.close_time ? Eigen::VectorXd((q_grasp - plan.q) / o.close_time) : zero;
        r->tau = u * tau_grasp;
      },
      o.max_displacement, false);
  mjModel* m = sim.m();
  mjData* d = sim.d();
  DataPtr grasped(mj_makeData(m));
  mj_copyData(grasped.get(), m, d);
  auto restart = [&] { mj_copyData(d, m, grasped.get()); };
  HoldAndDisturb(object, task, plan, o, q_grasp, tau_grasp, restart, &sim, &phases);
  if (task.steps > 0) {
    restart();
    Track(hand, targets, o, &sim, &phases, &rep);
  }

  rep.final_q = sim.Q();
  rep.final_base = sim.Base();
  rep.final_object_pose = sim.ObjectPose();
  sim.Touching(&rep.fingers_in_contact, &rep.other_links_in_contact);
  rep.max_penetration = sim.max_penetration();
  rep.passed = rep.reason.empty();
  rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return rep;
}

}  // namespace tvmmp::sim

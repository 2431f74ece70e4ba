// The grasp-system model of metric/spec.md sections 1-2: object, contacts with their states, joints with
// their operating ranges, REFS and RVDS. Independent of any hand model or mesh.
//
// Frames and units: everything in the world frame, SI units (m, N, N m, rad, rad/s).
// Twist rdot = [v; w] of the object origin p_O (planar: [vx, vy, w]); wrench = [f; m] about p_O.
#pragma once

#include <string>
#include <vector>

#include "tvmmp/metric/operating_range.h"
#include "tvmmp/metric/types.h"

namespace tvmmp {

/// Contact states of Sec. II-A: F static friction, N frictionless, S kinetic friction
/// (sliding), D about to detach (no force).
enum class ContactState { kF, kN, kS, kD };
const char* ToString(ContactState s);
/// Parses "F", "N", "S", "D"; throws Error otherwise.
ContactState ParseContactState(const std::string& s);

enum class FrictionCone { kCircumscribed, kInscribed };
const char* ToString(FrictionCone c);

struct Contact {
  std::string name;
  ContactState state = ContactState::kF;
  VectorXd position;         ///< p_i, d numbers [m]
  VectorXd normal;           ///< n_i, unit, pointing INTO the object
  double mu = 0.0;           ///< friction coefficient (F and S)
  bool environment = false;  ///< contact with the fixed world: jacobian is zero
  MatrixXd jacobian;         ///< J_i, d x M: finger point velocity = J_i qdot
  MatrixXd tangents;         ///< T_i, (d-1) x d rows t1, t2; empty: the spec's rule
  VectorXd slip;             ///< s_i, world frame, S only (relative weight of the slip)
};

struct Joint {
  std::string name;
  int range = 0;                ///< index into GraspSystem::ranges
  double gravity_torque = 0.0;  ///< g_f entry [N m]: torque holding the finger's own links
};

/// The most sides a friction pyramid may have: 1024 gives a relative cone error of 5e-6, more
/// only costs LP rows (10^7 sides would need gigabytes).
inline constexpr int kMaxFrictionConeSides = 1024;

struct GraspSystem {
  int dimension = 3;  ///< d: 3 spatial, 2 planar
  VectorXd object_origin;
  int friction_cone_sides = 16;
  FrictionCone friction_cone = FrictionCone::kCircumscribed;
  std::vector<OperatingRange> ranges;
  std::vector<std::string> range_names;
  std::vector<Joint> joints;
  std::vector<Contact> contacts;
  std::vector<VectorXd> refs;       ///< REFS vertices w_k (D numbers each)
  std::vector<VectorXd> rvds;       ///< RVDS vertices rhat_l (D numbers each)
  std::vector<VectorXd> rvds_cone;  ///< rows of A_rvd (D numbers each), Problem 1 only

  int twist_dim() const { return dimension == 3 ? 6 : 3; }
  int num_joints() const { return static_cast<int>(joints.size()); }
  int num_slip_points() const;

  /// Checks every size, number and convention, and normalises normals that are unit within
  /// 1e-6. Throws Error whose message starts with the offending field, e.g.
  /// "contacts[2] (f1_tip).normal: ...". Called by the loader and the builders.
  void Finalize();
};

/// Tangent rows T_i of a contact (metric/spec.md section 1): the given ones, or the spec's rule.
MatrixXd ContactTangents(const Contact& c, int dimension);

/// G_i (D x d): G_i f is the wrench about p_O of a force f applied at p_i.
MatrixXd GraspBlock(const VectorXd& p_i, const VectorXd& p_O);

/// Rows of the linearised friction pyramid V_i (eq. (23)): V_i f <= 0.
MatrixXd FrictionPyramid(const VectorXd& normal, const MatrixXd& tangents, double mu, int sides, FrictionCone cone);

/// The paper's rule for S-point slip (metric/spec.md section 2, Sec. V): with the intended object twist
/// rdot*, qdot* = J_c^+ G_c^T rdot* (least squares over the F rows and the N/S normal rows), and
/// every S-point gets s_i = G_i^T rdot* - J_i qdot* projected on its tangent plane. Throws Error
/// when a slip comes out zero (the intended twist makes that point stick).
void SetSlipFromIntendedTwist(GraspSystem* system, const VectorXd& intended_twist);

}  // namespace tvmmp

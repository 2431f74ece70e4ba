// The paper's numerical examples (Watanabe, IROS 2008, Sec. V) built on the hand model, as spec
// section 7 reads them: the object a ball of radius 0.1 m, the paper's hand from
// configs/hands/paper_hand.yaml with its links as segments (contacts on the link axes).
#pragma once

#include <string>

#include "tvmmp/geometry/hand.h"
#include "tvmmp/metric/grasp_system.h"

namespace tvmmp::paper {

constexpr double kRadius = 0.1;  ///< the ball [m]

/// Case 1 (Problem 1): F1 and F3 hold the ball at p_O = (0.075, 0, 0.1). F1 touches with its
/// second link, tangent at (-0.022, 0, 0.074); F3 with its first link lying on the base under
/// the ball at (0.075, 0, 0) and its second link tangent at (0.171, 0, 0.072). REFS: the weight
/// mg = 1 N. `s_point` (Case 1b): F3's contact nearer the base slides, slip +x, and the RVDS
/// cone keeps the rotational velocities zero.
struct Case1 {
  GraspSystem system;
  Eigen::VectorXd q;
  double f1_s = 0.0;  ///< where F1's contact lies on its second link [m from the elbow]
};
Case1 BuildCase1(const geometry::Hand& hand, bool s_point);

/// Case 2 (Problem 2) with the ball lifted by `lift`: F1 and F3 hold it by their fingertips
/// (F-points, fixed on the ball), F2 and F4 touch it with the ends of their second links
/// (`side`: N, or S with the paper's slip rule for rdot* = +z) and slide: at lift > 0 each
/// touches the ball point nearest to where its link end was in `q_start` (the previous step).
/// Every finger follows by IK from `q_start`; the ball-base D-point exists only at lift 0.
struct Case2Options {
  ContactState side = ContactState::kN;
  double lift = 0.0;
  double mu = 0.3;
  double mg = 1.0;
  bool pyramid_rvds = true;  ///< the paper's RVDS pyramid; false: the single direction +z
};
struct Case2 {
  bool reachable = false;
  std::string reason;  ///< why not, when not reachable
  GraspSystem system;
  Eigen::VectorXd q;
};
Case2 BuildCase2(const geometry::Hand& hand, const Case2Options& options, const Eigen::VectorXd& q_start);
/// The joint values Case 2 starts its IK from (fingers bent towards the ball).
Eigen::VectorXd Case2StartPose();

}  // namespace tvmmp::paper

// The planner's internal vocabulary: contacts in the object's frame, finger placements, and
// candidate grasps as the stages pass them on.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "scene.h"
#include "tvmmp/planner/planner.h"

namespace tvmmp::planner {

// A contact on the object in its own frame: the point and the outward surface normal.
// `part`: the part of the finger's tip that touches there (TipModel; 0 is the tip sphere), whose
// centre IK keeps its radius from the point along the normal.
struct LocalContact {
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), outward = Eigen::Vector3d::UnitZ();
  int part = 0;
};

// One finger touching the object: its contact and its own joints (Finger::own_dofs, in order).
struct Placement {
  LocalContact contact;
  Eigen::VectorXd q;
};

// Valid placements per finger (a fixed hand's fingers are independent).
using PlacementLibrary = std::vector<std::vector<Placement>>;

struct Candidate {
  Verdict reject;  // nothing: valid
  Eigen::VectorXd q;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  std::vector<LocalContact> contacts;  // one per finger
  std::vector<int> placement;          // fixed hands: the library entry of each finger
  double tvmmp = 0.0;
};

// A candidate followed along the trajectory.
struct Followed {
  Candidate grasp;
  std::vector<ProfilePoint> profile;
};

inline std::uint64_t Mix(std::uint64_t x) {  // splitmix64
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// A warm-started LP's optimum depends in its last bits on the bases it started from, that is on
// which thread scored which candidates before: candidates are ranked by TVMMP rounded to 1e-9
// (ties keep the sampling order), so that the ranking, and the run, depend on the seed only.
double SortKey(double tvmmp);

// The minimum TVMMP of a profile (0 when empty).
double MinOf(const std::vector<ProfilePoint>& profile);

// The largest distance between corresponding contacts of two grasps [m].
double ContactDistance(const Candidate& a, const Candidate& b);
// Whether c's contacts differ from those of every grasp in `taken` by more than `distance` [m].
bool FarFromAll(const Candidate& c, const std::vector<const Candidate*>& taken, double distance);

}  // namespace tvmmp::planner

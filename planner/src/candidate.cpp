#include "candidate.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tvmmp::planner {

double SortKey(double tvmmp) { return std::round(tvmmp * 1e9); }

double MinOf(const std::vector<ProfilePoint>& profile) {
  double m = std::numeric_limits<double>::infinity();
  for (const ProfilePoint& p : profile) m = std::min(m, p.tvmmp);
  return profile.empty() ? 0.0 : m;
}

double ContactDistance(const Candidate& a, const Candidate& b) {
  double d = 0.0;
  for (size_t f = 0; f < a.contacts.size() && f < b.contacts.size(); ++f)
    d = std::max(d, (a.contacts[f].point - b.contacts[f].point).norm());
  return d;
}

bool FarFromAll(const Candidate& c, const std::vector<const Candidate*>& taken, double distance) {
  for (const Candidate* t : taken) {
    if (ContactDistance(c, *t) <= distance) return false;
  }
  return true;
}

}  // namespace tvmmp::planner

// JSON of the metric's results, shared by the tools (tvmmp, reproduce-paper, plan-grasp).
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "json_writer.h"
#include "tvmmp/metric/measure.h"
#include "tvmmp/metric/polytope.h"

namespace tvmmp::apps {

/// A list of vectors as a JSON array of arrays.
inline std::string JsonRows(const std::vector<VectorXd>& rows) {
  std::string o = "[";
  for (size_t i = 0; i < rows.size(); ++i) o += (i ? ", " : "") + JsonArray(rows[i]);
  return o + "]";
}

/// The polytope result in the `tvmmp polytope --json` format.
inline std::string PolytopeJson(const PolytopeResult& r) {
  std::ostringstream o;
  o << "{\"status\": " << JsonString(ToString(r.status));
  o << ", \"affine_dimension\": " << (r.affine_dimension >= 0 ? std::to_string(r.affine_dimension) : "null");
  o << ", \"origin\": " << JsonArray(r.origin);
  std::vector<VectorXd> basis;
  for (Eigen::Index i = 0; i < r.basis.rows(); ++i) basis.push_back(r.basis.row(i).transpose());
  o << ", \"basis\": " << JsonRows(basis);
  o << ", \"vertices\": " << JsonRows(r.vertices);
  o << ", \"facets\": [";
  for (size_t i = 0; i < r.facets.size(); ++i) {
    o << (i ? ", " : "") << "{\"normal\": " << JsonArray(r.facets[i].normal)
      << ", \"offset\": " << JsonNumber(r.facets[i].offset) << "}";
  }
  o << "]";
  o << ", \"volume\": " << JsonNumber(r.volume);
  o << ", \"relative_volume\": " << JsonNumber(r.relative_volume);
  o << ", \"lp_count\": " << r.stats.lp_count;
  o << ", \"unbounded_direction\": " << (r.unbounded_direction.size() > 0 ? JsonArray(r.unbounded_direction) : "null");
  o << ", \"failed_refs\": " << (r.failed_refs >= 0 ? std::to_string(r.failed_refs) : "null");
  o << ", \"reason\": " << (r.reason.empty() ? "null" : JsonString(r.reason));
  o << ", \"tolerance\": " << JsonNumber(r.tolerance);
  o << ", \"volume_error_bound\": " << JsonNumber(r.volume_error_bound);
  std::vector<VectorXd> rounding;
  for (Eigen::Index i = 0; i < r.rounding.rows(); ++i) rounding.push_back(r.rounding.row(i).transpose());
  o << ", \"rounding\": " << JsonRows(rounding);
  o << ", \"rounding_center\": " << JsonArray(r.rounding_center);
  const PolytopeStats& st = r.stats;
  o << ", \"stats\": {\"rounds\": " << st.rounds << ", \"hull_calls\": " << st.hull_calls
    << ", \"joggled_hulls\": " << st.joggled_hulls << ", \"grazing_vertices\": " << st.grazing_vertices
    << ", \"hull_confirmed\": " << st.hull_confirmed << ", \"recut_attempts\": " << st.recut_attempts
    << ", \"rebuilds\": " << st.rebuilds << ", \"merged_vertices\": " << st.merged_vertices
    << ", \"dropped_vertices\": " << st.dropped_vertices << ", \"rounding_passes\": " << st.rounding_passes
    << ", \"rounding_aspect\": " << JsonNumber(st.rounding_aspect)
    << ", \"oracle_seconds\": " << JsonNumber(st.oracle_seconds)
    << ", \"hull_seconds\": " << JsonNumber(st.hull_seconds)
    << ", \"volume_seconds\": " << JsonNumber(st.volume_seconds)
    << ", \"total_seconds\": " << JsonNumber(st.total_seconds) << "}}";
  return o.str();
}

/// The measure result in the `tvmmp measure --json` format.
inline std::string MeasureJson(const MeasureResult& r) {
  std::ostringstream o;
  o << "{\"status\": " << JsonString(ToString(r.status));
  o << ", \"tvmmp\": " << JsonNumber(r.tvmmp);
  o << ", \"binding\": ";
  if (r.binding_rvds >= 0) {
    o << "{";
    if (!r.robust) o << "\"refs\": " << r.binding_refs << ", ";
    o << "\"rvds\": " << r.binding_rvds << "}";
  } else {
    o << "null";
  }
  o << ", \"pairs\": [";
  for (size_t i = 0; i < r.pairs.size(); ++i) {
    const PairResult& p = r.pairs[i];
    o << (i ? ", " : "") << "{";
    if (!r.robust) o << "\"refs\": " << p.refs << ", ";
    o << "\"rvds\": " << p.rvds << ", \"status\": " << JsonString(ToString(p.status))
      << ", \"alpha\": " << JsonNumber(p.alpha) << "}";
  }
  o << "], \"distribution\": [";
  for (size_t l = 0; l < r.distribution.size(); ++l) {
    o << (l ? ", " : "") << JsonArray(r.distribution[l]);
  }
  o << "]";
  o << ", \"failed_refs\": " << (r.failed_refs >= 0 ? std::to_string(r.failed_refs) : "null");
  o << ", \"reason\": " << (r.reason.empty() ? "null" : JsonString(r.reason));
  o << ", \"lp_count\": " << r.lp_count << "}";
  return o.str();
}

}  // namespace tvmmp::apps

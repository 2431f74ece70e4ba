// The MuJoCo simulation's report as JSON (simulate-grasp --json, plan-grasp --simulate).
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "json_writer.h"
#include "tvmmp/sim/simulate.h"

namespace tvmmp::apps {

inline std::string JsonStrings(const std::vector<std::string>& v) {
  std::string o = "[";
  for (size_t i = 0; i < v.size(); ++i) o += (i ? ", " : "") + JsonString(v[i]);
  return o + "]";
}

inline std::string SimReportJson(const sim::SimReport& r) {
  std::ostringstream o;
  o << "{\"passed\": " << (r.passed ? "true" : "false")
    << ", \"reason\": " << (r.reason.empty() ? "null" : JsonString(r.reason)) << ", \"phases\": [";
  for (size_t i = 0; i < r.phases.size(); ++i) {
    const sim::PhaseResult& p = r.phases[i];
    o << (i ? ", " : "") << "{\"name\": " << JsonString(p.name) << ", \"passed\": " << (p.passed ? "true" : "false")
      << ", \"displacement\": " << JsonNumber(p.displacement) << ", \"rotation\": " << JsonNumber(p.rotation)
      << ", \"final_displacement\": " << JsonNumber(p.final_displacement)
      << ", \"duration\": " << JsonNumber(p.duration) << ", \"why\": " << (p.why.empty() ? "null" : JsonString(p.why))
      << "}";
  }
  o << "], \"tracking_error\": " << JsonNumber(r.tracking_error)
    << ", \"tracking_rotation\": " << JsonNumber(r.tracking_rotation)
    << ", \"max_penetration\": " << JsonNumber(r.max_penetration)
    << ", \"fingers_in_contact\": " << JsonStrings(r.fingers_in_contact)
    << ", \"other_links_in_contact\": " << JsonStrings(r.other_links_in_contact)
    << ", \"contact_model_error\": " << JsonNumber(r.contact_model_error)
    << ", \"object_convex\": " << (r.object_convex ? "true" : "false") << ", \"object_pieces\": " << r.object_pieces
    << ", \"simulated_seconds\": " << JsonNumber(r.simulated_seconds)
    << ", \"wall_seconds\": " << JsonNumber(r.wall_seconds) << ", \"notes\": " << JsonStrings(r.notes) << "}";
  return o.str();
}

}  // namespace tvmmp::apps

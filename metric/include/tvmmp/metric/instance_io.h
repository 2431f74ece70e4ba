// The instance file of metric/spec.md section 6 (YAML; JSON is accepted as YAML): load with full
// validation, and write back so that a re-load gives the same numbers.
#pragma once

#include <string>

#include "tvmmp/metric/grasp_system.h"

namespace tvmmp {

/// Reads and validates an instance file. Throws Error with one line
/// "<path>: <field>: <what is wrong> (<value>)", e.g.
/// "grasp.yaml: contacts[1] (f2_tip).normal: [0, 0, 2] has length 2, expected a unit vector".
GraspSystem LoadInstance(const std::string& path);
/// Same from text; `source` names the text in messages.
GraspSystem ParseInstance(const std::string& text, const std::string& source);

/// The instance as YAML text (format tvmmp-instance/1, numbers with 17 significant digits).
std::string FormatInstance(const GraspSystem& system);
/// Writes FormatInstance() to `path` atomically (a temporary file renamed into place).
void SaveInstance(const GraspSystem& system, const std::string& path);

}  // namespace tvmmp

// plan-grasp batch: many planning jobs from a YAML manifest, one JSON line per entry appended as
// each finishes, resumable, in parallel, and in shards.
#pragma once

#include <string>
#include <vector>

namespace tvmmp::apps {

/// `plan-grasp batch MANIFEST --out FILE [--jobs N] [--shard i/n] [planner options]`; `data` is
/// the folder holding configs/ and meshes/. Returns the exit status (0 when every entry of the
/// shard has its line, whatever its status); bad usage or a malformed manifest throws Error.
int RunBatch(const std::vector<std::string>& args, const std::string& data);

}  // namespace tvmmp::apps

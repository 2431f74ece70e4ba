#include "plan_grasp_batch.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "cli.h"
#include "plan_grasp_run.h"
#include "tvmmp/error.h"
#include "tvmmp/yaml_fields.h"

namespace tvmmp::apps {
namespace {

namespace fs = std::filesystem;

const char* kBatchUsage =
    "usage: plan-grasp batch MANIFEST --out FILE [--jobs N] [--shard i/n] [--time-limit S]\n"
    "                        [--max-candidates N] [--refine-evaluations N] [--simulate [K]]\n"
    "                        [--friction-safety K]\n"
    "\n"
    "Plans every entry of MANIFEST, a YAML list of\n"
    "  {object: PATH, task: NAME|PATH, hand: NAME|PATH, seed: N, scale: S}\n"
    "(all but object optional: lift, paper_hand, seed 1, scale 1; paths relative to the\n"
    "manifest's folder), and appends one JSON line per entry to FILE as it finishes: the\n"
    "single-run result with \"entry\": {index, object, task, hand, seed, scale} first, or\n"
    "{\"entry\": ..., \"status\": \"error\", \"error\": \"input\"|\"unreachable\", \"reason\": ...}.\n"
    "Entries already in FILE are skipped (a killed batch resumes where it stopped).\n"
    "  --out FILE      the JSON-lines file (created, or appended to)\n"
    "  --jobs N        entries planned at once, each on its share of the cores (default 1)\n"
    "  --shard i/n     only the entries whose index is i modulo n (0 <= i < n)\n"
    "  --scene-dir DIR for each grasp found: DIR/<index>_<object>.glb (the scene, one node per\n"
    "                  link), _scene.png (its rendering) and _profile.png (TVMMP along the\n"
    "                  trajectory), written before the entry's line\n"
    "  --time-limit S, --max-candidates N, --refine-evaluations N, --simulate [K],\n"
    "  --friction-safety K   per entry, as plan-grasp (each line then carries its simulation)\n"
    "A summary goes to stderr at the end: entries ok, failed by reason, skipped, time.\n"
    "Exit status: 0 when every entry of the shard has its line; 2 on a malformed manifest or\n"
    "bad options (nothing written).\n";

struct Entry {
  int index = 0;
  std::string object_text;  // as in the manifest
  PlanJob job;              // paths resolved
  std::uint64_t seed = 1;
  std::string prefix;  // how its line starts in the output
};

// A manifest path is relative to the manifest's folder; a name (no '/', no extension) is left
// for the data folder's configs.
std::string Resolve(const std::string& text, const fs::path& dir, bool may_be_name) {
  if (may_be_name && text.find('/') == std::string::npos && fs::path(text).extension().empty()) return text;
  const fs::path p(text);
  return p.is_absolute() ? text : (dir / p).lexically_normal().string();
}

std::vector<Entry> ReadManifest(const std::string& path) {
  const YAML::Node root = yaml::LoadFile(path, "manifest");
  if (!root.IsSequence()) throw Error(path + ": expected a YAML list of entries {object: PATH, ...}");
  const fs::path dir = fs::absolute(path).parent_path();
  std::vector<Entry> out;
  for (size_t i = 0; i < root.size(); ++i) {
    const YAML::Node n = root[i];
    const std::string where = path + ": entry " + std::to_string(i);
    if (!n.IsMap()) throw Error(where + ": expected a map {object: PATH, ...}");
    Entry e;
    e.index = static_cast<int>(i);
    try {
      for (const auto& kv : n) {
        const std::string k = yaml::Key(kv.first, "key");
        if (k != "object" && k != "task" && k != "hand" && k != "seed" && k != "scale") {
          yaml::Fail("unknown key '" + k + "'", "expected one of: object, task, hand, seed, scale");
        }
      }
      if (!n["object"]) yaml::Fail("object", "missing");
      e.object_text = yaml::String(n["object"], "object");
      if (e.object_text.empty()) yaml::Fail("object", "missing");
      e.job.object = Resolve(e.object_text, dir, false);
      if (n["task"]) e.job.task = Resolve(yaml::String(n["task"], "task"), dir, true);
      if (n["hand"]) e.job.hand = Resolve(yaml::String(n["hand"], "hand"), dir, true);
      if (n["seed"]) e.seed = static_cast<std::uint64_t>(yaml::Integer(n["seed"], "seed", 0, 9000000000000000LL));
      if (n["scale"]) {
        e.job.scale = yaml::Number(n["scale"], "scale");
        if (!(e.job.scale >= 1e-6 && e.job.scale <= 1e6))
          yaml::Fail("scale", "'" + n["scale"].Scalar() + "' is not a number in [1e-06, 1e+06]");
      }
    } catch (const Error& err) {
      throw Error(where + ": " + err.what());
    }
    e.prefix =
        "{\"entry\": {\"index\": " + std::to_string(e.index) + ", \"object\": " + JsonString(e.object_text) + ",";
    out.push_back(e);
  }
  return out;
}

std::string EntryJson(const Entry& e) {
  return "{\"index\": " + std::to_string(e.index) + ", \"object\": " + JsonString(e.object_text) +
         ", \"task\": " + JsonString(e.job.task) + ", \"hand\": " + JsonString(e.job.hand) +
         ", \"seed\": " + std::to_string(e.seed) + ", \"scale\": " + JsonNumber(e.job.scale) + "}";
}

// The entries already in `out` (complete lines); a partial last line (a killed write) is cut.
std::set<int> DoneEntries(const std::string& out, const std::vector<Entry>& entries) {
  std::set<int> done;
  if (!fs::exists(out)) return done;
  std::string text;
  {
    std::ifstream f(out, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    text = ss.str();
  }
  const size_t complete = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  if (complete < text.size()) fs::resize_file(out, complete);
  std::map<std::string, int> by_prefix;
  for (const Entry& e : entries) by_prefix[e.prefix] = e.index;
  std::istringstream lines(text.substr(0, complete));
  for (std::string line; std::getline(lines, line);) {
    for (const auto& kv : by_prefix) {
      if (line.compare(0, kv.first.size(), kv.first) == 0) done.insert(kv.second);
    }
  }
  return done;
}

// Appends one whole line and flushes it to the disk before the next entry is counted as done.
// A kill at any moment leaves complete lines and at most one partial last line, which the next
// run cuts (DoneEntries); a power cut loses at most the line being written.
bool AppendLine(int fd, const std::string& line) {
  for (size_t at = 0; at < line.size();) {
    const ssize_t n = ::write(fd, line.data() + at, line.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    at += static_cast<size_t>(n);
  }
  return ::fdatasync(fd) == 0 || errno == EINVAL;  // EINVAL: a pipe or device, nothing to sync
}

// The batch's options: where results go, its share of the manifest, and the planner options
// every entry starts from.
struct BatchOptions {
  std::string out, scene_dir;
  int jobs = 1, shard_i = 0, shard_n = 1, simulate = 0;
  planner::PlannerOptions base;
};

// --shard i/n into *o (Error for anything but whole numbers with 0 <= i < n <= 1000000).
void ParseShard(const std::string& v, BatchOptions* o) {
  const size_t slash = v.find('/');
  long long i = -1, n = -1;
  try {
    if (slash == std::string::npos) throw Error("");
    i = IntegerIn("plan-grasp batch", "--shard", v.substr(0, slash), 0, 1000000);
    n = IntegerIn("plan-grasp batch", "--shard", v.substr(slash + 1), 1, 1000000);
  } catch (const Error&) {
    i = n = -1;
  }
  if (n < 1 || i < 0 || i >= n)
    throw Error("plan-grasp batch: --shard '" + v + "': expected i/n, whole numbers with 0 <= i < n <= 1000000");
  o->shard_i = static_cast<int>(i);
  o->shard_n = static_cast<int>(n);
}

std::vector<std::string> ParseBatchOptions(const std::vector<std::string>& args, BatchOptions* o, bool* help) {
  planner::PlannerOptions& base = o->base;
  return ParseOptions(
      args, "plan-grasp batch", kBatchUsage,
      [&](const std::string& a, const std::function<std::string()>& value) {
        if (a == "--out") {
          o->out = value();
        } else if (a == "--scene-dir") {
          o->scene_dir = value();
        } else if (a == "--jobs") {
          o->jobs = static_cast<int>(IntegerIn("plan-grasp batch", a, value(), 1, 1024));
        } else if (a == "--shard") {
          ParseShard(value(), o);
        } else if (a == "--time-limit") {
          base.time_limit = NumberIn("plan-grasp batch", a, value(), 0, 1e6);
        } else if (a == "--max-candidates") {
          base.search.max_candidates = static_cast<int>(IntegerIn("plan-grasp batch", a, value(), 1, 100000000));
        } else if (a == "--refine-evaluations") {
          base.refine.evaluations = static_cast<int>(IntegerIn("plan-grasp batch", a, value(), 0, 1000000));
        } else if (a == "--simulate") {
          o->simulate = 8;
        } else if (a.rfind("--simulate=", 0) == 0) {
          o->simulate = static_cast<int>(IntegerIn("plan-grasp batch", "--simulate", a.substr(11), 1, 1000));
        } else if (a == "--friction-safety") {
          base.contact.friction_safety = NumberIn("plan-grasp batch", a, value(), 0.999999, 100.000001);
        } else {
          return false;
        }
        return true;
      },
      help);
}

// The results file, opened for appending and locked for this batch alone (the lock goes with
// the process, also when it is killed).
int OpenResults(const std::string& out) {
  const int fd = ::open(out.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(out + ": cannot open for appending: " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    throw Error("plan-grasp batch: " + out +
                " is being written by another plan-grasp batch (locked); wait for it or use another --out");
  }
  return fd;
}

std::string ErrorLine(const Entry& e, const char* error, const std::string& reason) {
  return "{\"entry\": " + EntryJson(e) + ", \"status\": \"error\", \"error\": \"" + error +
         "\", \"reason\": " + JsonString(reason) + "}\n";
}

// Entry e planned (with `threads`) into its results line; *kind is empty for a grasp, else
// what failed ("no_grasp", "unreachable", "input", "output"). With a scene folder, a grasp's
// .glb and PNGs are written there (all or none).
std::string EntryLine(const Entry& e, const BatchOptions& b, const std::string& data, int threads, std::string* kind) {
  planner::PlannerOptions opt = b.base;
  opt.seed = e.seed;
  opt.threads = threads;
  try {
    PlanJob job = e.job;
    job.simulate = b.simulate;
    const PlanOutcome o = RunJob(job, data, opt);
    if (o.result.status == planner::PlanStatus::kUnreachable) {
      *kind = "unreachable";
      return ErrorLine(e, "unreachable", o.result.reason);
    }
    *kind = o.result.ok() ? "" : "no_grasp";
    if (o.result.ok() && !b.scene_dir.empty()) {
      const std::string stem = (fs::path(b.scene_dir) / (std::to_string(e.index) + "_" + o.object.name)).string();
      try {
        StagedFiles files;
        const std::vector<geometry::NamedMesh> meshes = planner::GraspScene(o.hand, o.object, o.result);
        geometry::WriteMeshes(files.Stage(stem + ".glb"), meshes);
        ScenePng("plan-grasp batch", files.Stage(stem + "_scene.png"), o, meshes);
        ProfilePng("plan-grasp batch", files.Stage(stem + "_profile.png"), o);
        files.Commit();
      } catch (const Error& err) {
        *kind = "output";
        return ErrorLine(e, "output", err.what());
      }
    }
    return "{\"entry\": " + EntryJson(e) + ", " +
           ResultJson(o.result, o.hand, o.object, o.task, b.simulate > 0 ? &o.simulations : nullptr).substr(1);
  } catch (const Error& err) {
    *kind = "input";
    return ErrorLine(e, "input", err.what());
  } catch (const std::exception& err) {
    // Anything else (a YAML type yaml-cpp cannot convert, memory): this entry's error line,
    // not the end of the batch.
    *kind = "input";
    return ErrorLine(e, "input",
                     std::string("entry ") + std::to_string(e.index) + " (" + e.object_text + "): " + err.what());
  }
}

}  // namespace

int RunBatch(const std::vector<std::string>& args, const std::string& data) {
  BatchOptions b;
  bool help = false;
  const std::vector<std::string> pos = ParseBatchOptions(args, &b, &help);
  if (help) return 0;
  if (pos.size() != 1) throw Error("plan-grasp batch: expected one MANIFEST (see plan-grasp batch --help)");
  if (b.out.empty()) throw Error("plan-grasp batch: --out FILE is required");
  RefuseOverlaps("plan-grasp batch", {{"--out", b.out}}, {pos[0]});
  const std::vector<Entry> all = ReadManifest(pos[0]);
  if (!b.scene_dir.empty()) {
    RequireGnuplot("plan-grasp batch");
    std::error_code ec;
    fs::create_directories(b.scene_dir, ec);
    if (ec) throw Error(b.scene_dir + ": cannot create the scene folder: " + ec.message());
  }
  std::vector<Entry> mine;
  for (const Entry& e : all) {
    if (e.index % b.shard_n == b.shard_i) mine.push_back(e);
  }
  const int fd = OpenResults(b.out);
  const std::set<int> done = DoneEntries(b.out, mine);
  std::vector<const Entry*> todo;
  for (const Entry& e : mine) {
    if (!done.count(e.index)) todo.push_back(&e);
  }

  const auto t0 = std::chrono::steady_clock::now();
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = std::max(1, std::min<int>(b.jobs, static_cast<int>(todo.size())));
  std::mutex mutex;
  std::map<std::string, int> failed;
  int ok = 0;
  bool write_error = false;
  std::atomic<size_t> next{0};
  auto work = [&]() {
    for (size_t k; (k = next.fetch_add(1)) < todo.size();) {
      std::string kind;
      // The planner's threads: the results do not depend on them.
      const std::string line = EntryLine(*todo[k], b, data, std::max(1, cores / workers), &kind);
      std::lock_guard<std::mutex> lock(mutex);
      if (kind.empty()) {
        ++ok;
      } else {
        ++failed[kind];
      }
      if (!write_error) write_error = !AppendLine(fd, line);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < workers; ++t) pool.emplace_back(work);
  for (std::thread& t : pool) t.join();
  ::close(fd);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (write_error) throw Error(b.out + ": write failed (disk full?); the lines before it stand");

  int n_failed = 0;
  std::string reasons;
  for (const auto& kv : failed) {
    n_failed += kv.second;
    reasons += (reasons.empty() ? "" : ", ") + std::to_string(kv.second) + " " + kv.first;
  }
  char time[32];
  std::snprintf(time, sizeof time, "%.1f s", seconds);
  std::cerr << "plan-grasp batch: " << mine.size() << " entries (shard " << b.shard_i << "/" << b.shard_n << "): " << ok
            << " ok, " << n_failed << " failed" << (reasons.empty() ? "" : " (" + reasons + ")") << ", " << done.size()
            << " skipped, " << time << "\n";
  return 0;
}

}  // namespace tvmmp::apps

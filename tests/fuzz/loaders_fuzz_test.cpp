// Generated hostile inputs for every loader of the library: valid shipped files (instances,
// hands in YAML and URDF, tasks, objects, actuators, meshes in OBJ and PLY) mutated at random
// (bytes flipped, inserted and deleted, lines doubled, swapped and cut, numbers replaced by NaN,
// infinities, huge, negative and fractional values, scalars replaced by lists and maps, bad
// UTF-8, tabs). The property: a loader returns, or throws tvmmp::Error with one line that
// names the file; nothing else escapes, nothing crashes (the sanitizer build runs this suite).
// A loaded instance is also measured (and, planar, its polytope computed): outcomes are
// statuses, never exceptions.
//
// TVMMP_FUZZ_SEED (default 1) and TVMMP_FUZZ_CASES (default 300 per format) repeat or widen a
// run; the seed is printed.
#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <typeinfo>
#include <vector>

#include "tvmmp/error.h"
#include "tvmmp/geometry/actuator.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/geometry/mesh.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/metric/measure.h"
#include "tvmmp/metric/polytope.h"
#include "tvmmp/planner/object.h"
#include "tvmmp/planner/task.h"
#include "tvmmp/yaml_fields.h"

namespace tvmmp {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void Write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << text;
}

unsigned long EnvOr(const char* name, unsigned long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtoul(v, nullptr, 10) : fallback;
}

// Mutates text the way a broken editor, a bad download or a hostile user would.
class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::string Mutate(std::string s) {
    const int n = 1 + Pick(3);
    for (int k = 0; k < n && !s.empty(); ++k) s = Once(s);
    return s;
  }

 private:
  int Pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  size_t At(const std::string& s) { return std::uniform_int_distribution<size_t>(0, s.size() - 1)(rng_); }

  std::vector<std::string> Lines(const std::string& s) {
    std::vector<std::string> out;
    std::istringstream in(s);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  }
  static std::string Join(const std::vector<std::string>& lines) {
    std::string out;
    for (const std::string& l : lines) out += l + "\n";
    return out;
  }

  // The spans of number-like tokens.
  static std::vector<std::pair<size_t, size_t>> Numbers(const std::string& s) {
    std::vector<std::pair<size_t, size_t>> out;
    for (size_t i = 0; i < s.size();) {
      const bool start = (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '-') &&
                         (i == 0 || !std::isalnum(static_cast<unsigned char>(s[i - 1])));
      if (!start) {
        ++i;
        continue;
      }
      size_t j = i + 1;
      while (j < s.size() && (std::isdigit(static_cast<unsigned char>(s[j])) || s[j] == '.' || s[j] == 'e' ||
                              s[j] == 'E' || s[j] == '-' || s[j] == '+'))
        ++j;
      if (j > i + (s[i] == '-' ? 1 : 0)) out.emplace_back(i, j - i);
      i = j;
    }
    return out;
  }

  std::string Once(const std::string& s) {
    static const std::vector<std::string> kNumbers = {"nan",
                                                      ".nan",
                                                      ".inf",
                                                      "-.inf",
                                                      "1e308",
                                                      "-1e308",
                                                      "1e-320",
                                                      "0",
                                                      "-0",
                                                      "-1",
                                                      "3.5",
                                                      "0.5",
                                                      "99999999999999999999",
                                                      "2147483648",
                                                      "1e9",
                                                      "0x10",
                                                      "1e400"};
    static const std::vector<std::string> kScalars = {"[a, b]", "{k: v}",        "",     "~",  "[]",        "{}",
                                                      "\"\"",   "[[1, 2], [3]]", "&a x", "*a", "!!binary x"};
    static const std::vector<std::string> kBytes = {"\t", "\xff", "\xc0\xaf", "\xe9", "\x00", ":", "[", "{", "]",
                                                    "-",  "\n",   "#",        "\"",   "'",    "<", ">", "&", "/"};
    switch (Pick(10)) {
      case 0: {  // flip a byte
        std::string t = s;
        t[At(t)] ^= static_cast<char>(1 << Pick(8));
        return t;
      }
      case 1: {  // insert a hostile byte or sequence
        std::string t = s;
        t.insert(At(t), kBytes[Pick(static_cast<int>(kBytes.size()))]);
        return t;
      }
      case 2: {  // delete a range
        const size_t a = At(s), len = 1 + static_cast<size_t>(Pick(40));
        return s.substr(0, a) + (a + len < s.size() ? s.substr(a + len) : "");
      }
      case 3: {  // truncate
        return s.substr(0, At(s));
      }
      case 4: {  // double a line
        std::vector<std::string> l = Lines(s);
        if (l.empty()) return s;
        const size_t i = static_cast<size_t>(Pick(static_cast<int>(l.size())));
        l.insert(l.begin() + static_cast<long>(i), l[i]);
        return Join(l);
      }
      case 5: {  // swap two lines
        std::vector<std::string> l = Lines(s);
        if (l.size() < 2) return s;
        std::swap(l[static_cast<size_t>(Pick(static_cast<int>(l.size())))],
                  l[static_cast<size_t>(Pick(static_cast<int>(l.size())))]);
        return Join(l);
      }
      case 6:
      case 7: {  // replace a number
        const auto nums = Numbers(s);
        if (nums.empty()) return s;
        const auto [a, len] = nums[static_cast<size_t>(Pick(static_cast<int>(nums.size())))];
        return s.substr(0, a) + kNumbers[Pick(static_cast<int>(kNumbers.size()))] + s.substr(a + len);
      }
      case 8: {  // replace a value after "key:" by a list, a map, nothing, an alias
        std::vector<size_t> colons;
        for (size_t i = 0; i + 1 < s.size(); ++i) {
          if (s[i] == ':' && s[i + 1] == ' ') colons.push_back(i + 2);
        }
        if (colons.empty()) return s;
        const size_t a = colons[static_cast<size_t>(Pick(static_cast<int>(colons.size())))];
        size_t b = a;
        while (b < s.size() && s[b] != ',' && s[b] != '}' && s[b] != '\n' && s[b] != ']') ++b;
        return s.substr(0, a) + kScalars[Pick(static_cast<int>(kScalars.size()))] + s.substr(b);
      }
      default: {  // re-indent a line
        std::vector<std::string> l = Lines(s);
        if (l.empty()) return s;
        std::string& line = l[static_cast<size_t>(Pick(static_cast<int>(l.size())))];
        line = (Pick(2) ? std::string(static_cast<size_t>(1 + Pick(6)), ' ') : std::string("\t")) + line;
        return Join(l);
      }
    }
  }

  std::mt19937_64 rng_;
};

class LoaderFuzz : public ::testing::Test {
 protected:
  void SetUp() override {
    seed_ = EnvOr("TVMMP_FUZZ_SEED", 1);
    cases_ = static_cast<int>(EnvOr("TVMMP_FUZZ_CASES", 300));
    std::cout << "fuzz seed " << seed_ << " (TVMMP_FUZZ_SEED), " << cases_ << " cases per format (TVMMP_FUZZ_CASES)\n";
    const fs::path src = TVMMP_SOURCE_DIR;
    // The mutated files sit where their originals do relative to configs/actuators and meshes/.
    root_ =
        fs::temp_directory_path() / ("tvmmp_fuzz_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                     "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    for (const char* d : {"hands", "objects", "tasks", "instances", "meshes"})
      fs::create_directories(root_ / "configs" / d);
    fs::create_directory_symlink(src / "configs" / "actuators", root_ / "configs" / "actuators");
    fs::create_directory_symlink(src / "meshes", root_ / "meshes");
  }
  void TearDown() override { fs::remove_all(root_); }

  // Loads `cases_` mutations of `original` written to `dir/name` with `load`; each either
  // succeeds or throws a one-line tvmmp::Error naming the file.
  void Fuzz(const std::string& original, const std::string& dir, const std::string& name,
            const std::function<void(const std::string&)>& load, std::uint64_t salt) {
    Mutator m(seed_ * 1000003u + salt);
    const fs::path path = root_ / "configs" / dir / name;
    int accepted = 0, refused = 0;
    for (int k = 0; k < cases_; ++k) {
      const std::string text = m.Mutate(original);
      Write(path, text);
      SCOPED_TRACE("case " + std::to_string(k) + " of " + name + " (seed " + std::to_string(seed_) + "):\n" +
                   text.substr(0, 2000));
      try {
        load(path.string());
        ++accepted;
      } catch (const Error& e) {
        ++refused;
        const std::string what = e.what();
        EXPECT_EQ(what.find('\n'), std::string::npos) << "not one line: " << what;
        EXPECT_NE(what.find(name), std::string::npos) << "does not name the file: " << what;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "escaped as " << typeid(e).name() << ", not tvmmp::Error: " << e.what();
      }
    }
    std::cout << name << ": " << accepted << " accepted, " << refused << " refused\n";
    EXPECT_GT(refused, 0) << "no mutation was refused: the mutator is not reaching the loader";
  }

  std::uint64_t seed_ = 1;
  int cases_ = 300;
  fs::path root_;
};

const fs::path kSrc = TVMMP_SOURCE_DIR;

// A "billion laughs" file made from `original`: nine levels of ten aliases each (10^9 scalars
// expanded from a few hundred bytes), either as one flow value in place of the value of the
// `which`-th "key: " (inline) or as top-level anchors with the last one used there.
std::string AliasBomb(const std::string& original, std::size_t which, bool inline_anchors) {
  const auto level = [](int i) {
    std::string s = "&b" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) s += (k ? ", " : "") + (i == 0 ? std::string("lol") : "*b" + std::to_string(i - 1));
    return s + "]";
  };
  std::vector<std::size_t> values;  // after a "key: " outside comments, not a list or map
  bool comment = false;
  for (std::size_t i = 0; i + 1 < original.size(); ++i) {
    if (original[i] == '#') comment = true;
    if (original[i] == '\n') comment = false;
    if (!comment && original[i] == ':' && original[i + 1] == ' ' && i + 2 < original.size() && original[i + 2] != '[' &&
        original[i + 2] != '{') {
      values.push_back(i + 2);
    }
  }
  const std::size_t a = values.at(which % values.size());
  std::size_t b = a;
  while (b < original.size() && original[b] != ',' && original[b] != '}' && original[b] != ']' && original[b] != '\n' &&
         original[b] != '#')
    ++b;
  std::string anchors, use;
  if (inline_anchors) {
    use = "[";
    for (int i = 0; i < 9; ++i) use += level(i) + ", ";
    use += "*b8]";
  } else {
    for (int i = 0; i < 9; ++i) anchors += "bomb" + std::to_string(i) + ": " + level(i) + "\n";
    use = "*b8";
  }
  return anchors + original.substr(0, a) + use + original.substr(b);
}

// Every YAML format the project reads refuses an alias bomb quickly with one line naming the
// file and the alias, in place of any of its values; and a file that uses aliases modestly still
// loads.
TEST(AliasBombs, RefusedByEveryYamlLoader) {
  const fs::path dir = fs::temp_directory_path() /
                       ("tvmmp_alias_bombs_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(dir);
  fs::create_directories(dir / "configs" / "hands");
  fs::create_directory_symlink(kSrc / "configs" / "actuators", dir / "configs" / "actuators");
  fs::create_directory_symlink(kSrc / "meshes", dir / "meshes");
  const std::vector<std::tuple<fs::path, std::function<void(const std::string&)>>> formats = {
      {"configs/instances/planar_two_finger.yaml", [](const std::string& p) { (void)LoadInstance(p); }},
      {"configs/hands/paper_hand.yaml", [](const std::string& p) { (void)geometry::LoadHand(p); }},
      {"configs/tasks/lift.yaml", [](const std::string& p) { (void)planner::LoadTask(p); }},
      {"configs/objects/box.yaml", [](const std::string& p) { (void)planner::LoadObject(p); }},
      {"configs/actuators/re25_118752_g40.yaml", [](const std::string& p) { (void)geometry::LoadActuator(p); }},
  };
  int bombs = 0;
  for (const auto& [original, load] : formats) {
    const std::string text = Read(kSrc / original);
    const fs::path path = dir / "configs" / "hands" / ("bomb_" + original.filename().string());
    for (std::size_t which = 0; which < 40; which += 7) {
      for (const bool inline_anchors : {true, false}) {
        Write(path, AliasBomb(text, which, inline_anchors));
        SCOPED_TRACE(original.string() + ", value " + std::to_string(which) +
                     (inline_anchors ? ", inline" : ", top-level anchors"));
        const auto start = std::chrono::steady_clock::now();
        try {
          load(path.string());
          ADD_FAILURE() << "accepted an alias bomb";
        } catch (const Error& e) {
          const std::string what = e.what();
          EXPECT_EQ(what.find('\n'), std::string::npos) << what;
          EXPECT_NE(what.find(path.filename().string()), std::string::npos) << what;
          EXPECT_NE(what.find("alias '*b"), std::string::npos) << what;
        }
        // Generous for a sanitizer build; the unguarded loaders ran for minutes.
        EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
        ++bombs;
      }
    }
  }
  EXPECT_EQ(bombs, 60);
  // Aliases used as YAML intends, a value written once and reused, are not bombs; the bound is
  // on nodes added by expansion: 10^5 pass, 10^6 and more do not.
  const YAML::Node reused = yaml::Parse("limits: &lim [-1.5, 1.5]\nj1: *lim\nj2: *lim\n");
  EXPECT_EQ(reused["j2"].size(), 2u);
  std::string wide = "a: &a [";
  for (int k = 0; k < 1000; ++k) wide += (k ? ", " : "") + std::to_string(k);
  wide += "]\nb: [";
  for (int k = 0; k < 99; ++k) wide += (k ? ", " : "") + std::string("*a");
  EXPECT_NO_THROW(yaml::Parse(wide + "]\n"));  // 99 x 1001 nodes added
  for (int k = 0; k < 1000; ++k) wide += ", *a";
  EXPECT_THROW(yaml::Parse(wide + "]\n"), Error);  // 1099 x 1001
  fs::remove_all(dir);
}

TEST_F(LoaderFuzz, InstancesMeasuredOrRefused) {
  for (const char* name : {"planar_two_finger.yaml", "paper_case2_s.yaml"}) {
    Fuzz(
        Read(kSrc / "configs" / "instances" / name), "instances", name,
        [](const std::string& p) {
          const GraspSystem s = LoadInstance(p);
          // A loaded instance is scored to a status; the one contract the measure adds (a
          // non-zero RVDS vertex) is an Error that the command line prefixes with the file.
          try {
            (void)ComputeTvmmp(s);
            if (s.dimension == 2) (void)ComputeTvmp(s);
          } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("rvds"), std::string::npos) << e.what();
            throw Error(p + ": " + e.what());
          }
        },
        1);
  }
}

TEST_F(LoaderFuzz, HandsYamlAndUrdf) {
  Fuzz(
      Read(kSrc / "configs" / "hands" / "paper_hand.yaml"), "hands", "paper_hand.yaml",
      [](const std::string& p) { (void)geometry::LoadHand(p); }, 2);
  Fuzz(
      Read(kSrc / "configs" / "hands" / "coupled_hand.urdf"), "hands", "coupled_hand.urdf",
      [](const std::string& p) { (void)geometry::LoadHand(p); }, 3);
}

TEST_F(LoaderFuzz, TasksObjectsActuators) {
  Fuzz(
      Read(kSrc / "configs" / "tasks" / "lift.yaml"), "tasks", "lift.yaml",
      [](const std::string& p) { (void)planner::LoadTask(p); }, 4);
  Fuzz(
      Read(kSrc / "configs" / "tasks" / "turn.yaml"), "tasks", "turn.yaml",
      [](const std::string& p) { (void)planner::LoadTask(p); }, 5);
  Fuzz(
      Read(kSrc / "configs" / "objects" / "box.yaml"), "objects", "box.yaml",
      [](const std::string& p) { (void)planner::LoadObject(p); }, 6);
  Fuzz(
      Read(kSrc / "configs" / "actuators" / "re25_118752_g40.yaml"), "hands", "re25.yaml",
      [](const std::string& p) { (void)geometry::LoadActuator(p); }, 7);
}

TEST_F(LoaderFuzz, MeshesObjAndPly) {
  const auto load = [](const std::string& p) { (void)geometry::LoadMesh(p); };
  Fuzz(Read(kSrc / "meshes" / "box.obj"), "meshes", "box.obj", load, 8);
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\n"
      "property list uchar int vertex_indices\nend_header\n0 0 0\n0.1 0 0\n0 0.1 0\n0 0 0.1\n3 0 2 1\n3 0 1 3\n3 0 3 "
      "2\n3 1 2 3\n";
  Fuzz(ply, "meshes", "tetra.ply", load, 9);
}

}  // namespace
}  // namespace tvmmp

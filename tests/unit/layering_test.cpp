// Guards the architecture: includes only point down the layer list, and the
// deterministic core uses no clock, random source, thread, environment,
// ODE or socket API (except the named places outside the cycle).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::map<std::string, int> kRank = {
    {"core", 0},    {"config", 1},  {"model", 2},      {"can", 3},     {"arm", 4},
    {"qp", 5},      {"mpc", 6},     {"planner", 6},    {"pose", 6},    {"locomotion", 7}, {"estimation", 7},
    {"mission", 8}, {"runtime", 9}, {"manipulation", 10}, {"replay", 11}, {"campaign", 11}, {"cli", 12}};

struct Forbidden {
  std::regex pattern;
  std::string what;
  std::vector<std::string> allowed;  // path fragments where it is fine
};

std::vector<fs::path> coreFiles() {
  std::vector<fs::path> files;
  for (const char* root : {"include/locoman", "src"})
    for (const auto& e : fs::recursive_directory_iterator(root))
      if (e.is_regular_file() && (e.path().extension() == ".hpp" || e.path().extension() == ".cpp"))
        files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string moduleOf(const fs::path& p) {
  // include/locoman/<module>/x.hpp or src/<module>/x.cpp
  auto it = p.begin();
  if (*it == "include") ++it;
  ++it;
  return it->string();
}

}  // namespace

TEST(Layering, IncludesOnlyPointDown) {
  const std::regex inc(R"re(#include\s+"locoman/([a-z_]+)/)re");
  int checked = 0;
  for (const auto& f : coreFiles()) {
    const std::string mod = moduleOf(f);
    ASSERT_TRUE(kRank.count(mod)) << "unknown module folder " << f;
    std::ifstream in(f);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      std::smatch m;
      if (std::regex_search(line, m, inc)) {
        const std::string dep = m[1];
        ASSERT_TRUE(kRank.count(dep)) << f << ":" << n << " includes unknown module " << dep;
        EXPECT_TRUE(dep == mod || kRank.at(dep) < kRank.at(mod))
            << f << ":" << n << ": layer '" << mod << "' must not include '" << dep << "'";
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 10);
}

TEST(Layering, CoreIsDeterministicAndSelfContained) {
  const std::vector<Forbidden> rules = {
      {std::regex(R"(#include\s*<(chrono|thread|random|ctime|time\.h|future|mutex|condition_variable)>)"),
       "clock / thread / random header",
       // the campaign runner waits for and times whole runs (processes), outside any controller
       {"src/runtime/monotonic_clock.cpp", "src/cli/campaign_command.cpp"}},
      {std::regex(R"(\b(getenv|rand|srand|random_device|system_clock|steady_clock|clock_gettime|gettimeofday)\s*\()"),
       "clock, environment or random call", {"src/runtime/monotonic_clock.cpp"}},
      {std::regex(R"(#include\s*<ode/)"), "ODE header", {}},
      {std::regex(R"(#include\s*[<"](sim|hil)/)"), "sim / hil header", {"src/cli/"}},
      {std::regex(R"(#include\s*<(sys/socket\.h|linux/can\.h|linux/can/raw\.h|net/if\.h)>)"), "socket header",
       {"src/can/socketcan", "src/cli/"}},
  };
  for (const auto& f : coreFiles()) {
    const std::string path = f.generic_string();
    std::ifstream in(f);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      const auto c = line.find("//");
      const std::string code = c == std::string::npos ? line : line.substr(0, c);
      for (const auto& r : rules) {
        if (!std::regex_search(code, r.pattern)) continue;
        bool ok = false;
        for (const auto& a : r.allowed) ok = ok || path.find(a) != std::string::npos;
        EXPECT_TRUE(ok) << path << ":" << n << ": " << r.what << " in the core: " << line;
      }
    }
  }
}

// docs/architecture.md's layer table is kRank: every layer once, with its rank, in one table
// (rows "| rank | layer | `folder/` | holds |" between the table's head and the first line that is no row).
TEST(Layering, ArchitectureTableIsTheRanks) {
  std::ifstream in("docs/architecture.md");
  ASSERT_TRUE(in) << "docs/architecture.md";
  const std::regex row(R"re(^\| (\d+) \| ([a-z_]+) \| `([a-z_]+)/` \|)re");
  std::map<std::string, int> table;
  std::string line;
  bool in_table = false, seen = false;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.rfind("| rank | layer | folder | holds |", 0) == 0) {
      ASSERT_FALSE(seen) << "docs/architecture.md:" << n << ": a second layer table";
      in_table = seen = true;
      continue;
    }
    if (!in_table || line.rfind("|---", 0) == 0) continue;
    std::smatch m;
    if (!std::regex_search(line, m, row)) {
      in_table = false;  // the table ends at its first line that is no row
      continue;
    }
    const std::string layer = m[2];
    EXPECT_EQ(m[3].str(), layer) << "docs/architecture.md:" << n << ": the folder of layer " << layer;
    EXPECT_FALSE(table.count(layer)) << "docs/architecture.md:" << n << ": layer " << layer << " listed twice";
    table[layer] = std::stoi(m[1]);
  }
  ASSERT_TRUE(seen) << "docs/architecture.md has no layer table";
  for (const auto& [layer, rank] : kRank) {
    ASSERT_TRUE(table.count(layer)) << "docs/architecture.md's layer table lacks '" << layer << "' (kRank " << rank << ")";
    EXPECT_EQ(table.at(layer), rank) << "the rank of '" << layer << "' in docs/architecture.md";
  }
  for (const auto& [layer, rank] : table)
    EXPECT_TRUE(kRank.count(layer)) << "docs/architecture.md lists '" << layer << "', which kRank does not";
}

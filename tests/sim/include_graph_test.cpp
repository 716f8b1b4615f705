// The simulator's parts include one another without cycles. A part is a header and its source
// (contacts.h and contacts.cpp are "contacts"); part A depends on part B when a file of A
// includes "sim/B.h". A path of dependencies that comes back to where it started fails: e.g.
// contacts.cpp including world.h while world.h includes contacts.h.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// part -> the other parts its files include ("world" for #include "sim/world.h").
std::map<std::string, std::vector<std::string>> read_graph(const fs::path& dir) {
  std::map<std::string, std::vector<std::string>> graph;
  const std::regex include_line(R"re(^\s*#\s*include\s*"sim/([^"]+)")re");
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".h" && ext != ".cpp") continue;
    const std::string part = entry.path().stem().string();
    auto& edges = graph[part];
    std::ifstream in(entry.path());
    std::smatch m;
    for (std::string line; std::getline(in, line);) {
      if (!std::regex_search(line, m, include_line)) continue;
      const std::string included = fs::path(m[1].str()).stem().string();
      if (included != part) edges.push_back(included);
    }
  }
  return graph;
}

// Depth-first search; `path` holds the files on the way to `file`. Returns a cycle or "".
std::string find_cycle(const std::map<std::string, std::vector<std::string>>& graph,
                       const std::string& file, std::vector<std::string>& path,
                       std::set<std::string>& done) {
  for (size_t k = 0; k < path.size(); ++k) {
    if (path[k] != file) continue;
    std::string cycle;
    for (size_t m = k; m < path.size(); ++m) cycle += path[m] + " -> ";
    return cycle + file;
  }
  if (done.count(file)) return "";
  path.push_back(file);
  if (const auto it = graph.find(file); it != graph.end()) {
    for (const std::string& next : it->second) {
      const std::string cycle = find_cycle(graph, next, path, done);
      if (!cycle.empty()) return cycle;
    }
  }
  path.pop_back();
  done.insert(file);
  return "";
}

TEST(IncludeGraph, SimFilesHaveNoCycles) {
  const auto graph = read_graph(SWARMGRID_SIM_DIR);
  ASSERT_GT(graph.size(), 8u) << "sim/ not found at " << SWARMGRID_SIM_DIR;
  ASSERT_TRUE(graph.count("world"));
  std::set<std::string> done;
  for (const auto& [file, edges] : graph) {
    std::vector<std::string> path;
    EXPECT_EQ(find_cycle(graph, file, path, done), "") << "an include cycle";
  }
}

// The test itself finds a cycle when there is one.
TEST(IncludeGraph, FindsACycle) {
  const std::map<std::string, std::vector<std::string>> graph = {
      {"d", {"a"}}, {"a", {"b"}}, {"b", {"c"}}, {"c", {"a"}}};
  std::set<std::string> done;
  std::vector<std::string> path;
  EXPECT_EQ(find_cycle(graph, "d", path, done), "a -> b -> c -> a");
}

}  // namespace

// Where specs come from: the presets built into the binary, and spec files. Each preset is
// written as the JSON a user would put in a spec file (docs/spec.md), so `swarmgrid spec show
// NAME` is also a template to copy.

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "search/json_input.h"
#include "search/spec.h"

namespace swarmgrid {
namespace {

struct Preset {
  const char* name;
  const char* json;
};

// The paper's controller grid (Fig. 1): first four wheels fixed at (−0.7, −1.0, 1.0, −1.0),
// vl2 and vr2 over −1.0 … 1.0 in steps of 0.1, 30 seeds: 21 × 21 × 30 = 13,230 jobs.
constexpr const char* kPaperGrid = R"({
  "name": "paper-grid",
  "description": "The paper's controller grid (Fig. 1): vl2, vr2 in -1:0.1:1, 3 x 25 robots, 450 cm, 2400 s, 30 seeds.",
  "scenario": {"groups": 3, "robots_per_group": 25, "arena": 450.0, "duration": 2400.0,
               "bollards": false,
               "controller": {"vl0": -0.7, "vr0": -1.0, "vl1": 1.0, "vr1": -1.0,
                              "vl2": -0.7, "vr2": -1.0}},
  "axes": [{"field": "controller.vl2", "from": -1.0, "to": 1.0, "step": 0.1},
           {"field": "controller.vr2", "from": -1.0, "to": 1.0, "step": 0.1}],
  "seeds": 30
})";

// The paper's validation of the best controller: g ∈ {3, 5} × r/g ∈ {10, …, 30} × bollards
// off/on × 10 trials = 200 jobs, with u and pc every 10 s for the time-series figures.
constexpr const char* kPaperValidation = R"({
  "name": "paper-validation",
  "description": "The paper's validation: groups {3,5} x robots per group {10..30} x bollards off/on, best controller, 450 cm, 2400 s, 10 seeds, series every 10 s.",
  "scenario": {"arena": 450.0, "duration": 2400.0,
               "controller": {"vl0": -0.7, "vr0": -1.0, "vl1": 1.0, "vr1": -1.0,
                              "vl2": -0.7, "vr2": -1.0}},
  "axes": [{"field": "groups", "values": [3, 5]},
           {"field": "robots_per_group", "values": [10, 15, 20, 25, 30]},
           {"field": "bollards", "values": [false, true]}],
  "seeds": 10,
  "series_every": 10
})";

// Shaped like the paper grid at a size that finishes in about a minute on 2 cores.
constexpr const char* kDemo = R"({
  "name": "demo",
  "description": "A small controller grid shaped like paper-grid: vl2, vr2 in -1:0.2:1, 3 x 10 robots, 200 cm, 1200 s, 4 seeds (about a minute on 2 cores).",
  "scenario": {"groups": 3, "robots_per_group": 10, "arena": 200.0, "duration": 1200.0,
               "controller": {"vl0": -0.7, "vr0": -1.0, "vl1": 1.0, "vr1": -1.0,
                              "vl2": -0.7, "vr2": -1.0}},
  "axes": [{"field": "controller.vl2", "from": -1.0, "to": 1.0, "step": 0.2},
           {"field": "controller.vr2", "from": -1.0, "to": 1.0, "step": 0.2}],
  "seeds": 4
})";

// Small presets for tests: milliseconds per job.
constexpr const char* kTestTiny = R"({
  "name": "test-tiny",
  "description": "For tests: 2 x 2 controller cells x 2 seeds, 3 x 4 robots, 100 cm, 20 s.",
  "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
  "axes": [{"field": "controller.vl2", "values": [-0.7, 0.5]},
           {"field": "controller.vr2", "values": [-1.0, 0.5]}],
  "seeds": 2
})";

constexpr const char* kTestSmall = R"({
  "name": "test-small",
  "description": "For tests: 5 x 5 controller cells (-1:0.5:1) x 4 seeds = 100 jobs, 3 x 4 robots, 100 cm, 20 s.",
  "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
  "axes": [{"field": "controller.vl2", "from": -1.0, "to": 1.0, "step": 0.5},
           {"field": "controller.vr2", "from": -1.0, "to": 1.0, "step": 0.5}],
  "seeds": 4
})";

constexpr const char* kTestZip = R"({
  "name": "test-zip",
  "description": "For tests: robots per group zipped with the arena side, x bollards off/on, 2 seeds, 20 s.",
  "scenario": {"groups": 2, "duration": 20.0},
  "axes": [{"zip": [{"field": "robots_per_group", "values": [3, 6, 9]},
                    {"field": "arena", "values": [80.0, 110.0, 140.0]}]},
           {"field": "bollards", "values": [false, true]}],
  "seeds": 2
})";

constexpr const char* kTestSeries = R"({
  "name": "test-series",
  "description": "For tests: 2 group counts x 2 seeds with u and pc every 5 s, 3 x 4 robots, 100 cm, 20 s.",
  "scenario": {"robots_per_group": 4, "arena": 100.0, "duration": 20.0},
  "axes": [{"field": "groups", "values": [2, 3]}],
  "seeds": 2,
  "series_every": 5
})";

constexpr Preset kPresets[] = {
    {"paper-grid", kPaperGrid},
    {"paper-validation", kPaperValidation},
    {"demo", kDemo},
    {"test-tiny", kTestTiny},
    {"test-small", kTestSmall},
    {"test-zip", kTestZip},
    {"test-series", kTestSeries},
};

const Preset* find(std::string_view name) {
  for (const Preset& p : kPresets) {
    if (name == p.name) return &p;
  }
  return nullptr;
}

}  // namespace

std::vector<PresetInfo> presets() {
  std::vector<PresetInfo> out;
  for (const Preset& p : kPresets) {
    const Spec spec = load_preset(p.name);
    out.push_back({spec.name, spec.description});
  }
  return out;
}

bool is_preset(std::string_view name) {
  return find(name) != nullptr;
}

Spec load_preset(std::string_view name) {
  const Preset* p = find(name);
  if (p == nullptr) {
    throw std::invalid_argument("unknown preset \"" + std::string(name) +
                                "\"; `swarmgrid presets` lists them.");
  }
  return parse_spec(nlohmann::json::parse(p->json), "preset " + std::string(name));
}

using nlohmann::json;

Spec load_spec_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read spec file " + path + ".");
  std::stringstream buffer;
  buffer << in.rdbuf();
  json j;
  const JsonInputRules rules{[](const std::string& key) { return "spec key " + key; },
                             /*exact_numbers=*/true};
  try {
    j = parse_json_input(buffer.str(), rules);
  } catch (const JsonSyntaxError& e) {
    throw std::invalid_argument("spec file " + path + " is not valid JSON (" + e.what() + ").");
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("spec file " + path + ": " + e.what());
  }
  return parse_spec(j, "spec file " + path);
}

Spec load_spec(const std::string& name_or_path) {
  if (is_preset(name_or_path)) return load_preset(name_or_path);
  std::ifstream probe(name_or_path);
  if (!probe) {
    std::string names;
    for (const PresetInfo& p : presets()) names += (names.empty() ? "" : ", ") + p.name;
    throw std::invalid_argument("\"" + name_or_path + "\" is neither a preset (" + names +
                                ") nor a readable spec file.");
  }
  return load_spec_file(name_or_path);
}

}  // namespace swarmgrid

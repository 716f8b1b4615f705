// The scenario flags shared by `swarmgrid simulate` and `swarmgrid render` (moved out of
// simulate_command.cpp unchanged).

#include "cli/scenario_flags.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "cli/commands.h"
#include "search/json_input.h"
#include "search/scenario_json.h"

namespace swarmgrid::cli {
namespace {

sim::Scenario read_scenario_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw InputError("cannot read scenario file " + path + ": " + std::strerror(errno) + ".");
  }
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json json;
  const JsonInputRules rules{[](const std::string& key) { return "scenario key \"" + key + "\""; }};
  try {
    json = parse_json_input(text.str(), rules);
  } catch (const JsonSyntaxError& e) {
    throw InputError("scenario file " + path + " is not valid JSON (" + e.what() + ").");
  } catch (const std::invalid_argument& e) {
    throw InputError("scenario file " + path + ": " + e.what());
  }
  try {
    return scenario_from_json(json);
  } catch (const std::invalid_argument& e) {
    throw InputError("scenario file " + path + ": " + e.what());
  }
}

sim::Controller parse_controller(const std::string& text) {
  const std::string usage =
      "--controller needs six comma-separated numbers vl0,vr0,vl1,vr1,vl2,vr2, not \"" + text +
      "\".";
  const std::vector<double> values = parse_number_list(text, usage);
  for (double v : values) {
    if (!std::isfinite(v)) throw InputError(usage);
  }
  if (values.size() != 6) throw InputError(usage);
  return sim::Controller{values[0], values[1], values[2], values[3], values[4], values[5]};
}

}  // namespace

std::vector<double> parse_number_list(const std::string& text, const std::string& usage) {
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string token =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(token, &used);
    } catch (const std::exception&) {
      throw InputError(usage);
    }
    if (used != token.size()) throw InputError(usage);
    values.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return values;
}

// CLI11 would wrap "-1" around to 2^64 - 1; a seed is a plain decimal number.
uint64_t parse_seed(const std::string& text) {
  uint64_t seed = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, seed);
  if (text.empty() || ec != std::errc() || ptr != end) {
    throw std::invalid_argument(
        "--seed must be a whole number from 0 to 18446744073709551615, "
        "not \"" +
        text + "\".");
  }
  return seed;
}

// Defaults, then the scenario file, then each flag that was given.
sim::Scenario build_scenario(const ScenarioFlags& o) {
  sim::Scenario s = o.scenario_file.empty() ? sim::Scenario{} : read_scenario_file(o.scenario_file);
  if (o.groups_opt->count() > 0) s.groups = o.groups;
  if (o.robots_opt->count() > 0) s.robots_per_group = o.robots_per_group;
  if (o.arena_opt->count() > 0) s.arena = o.arena;
  if (o.duration_opt->count() > 0) s.duration = o.duration;
  if (o.bollards_opt->count() > 0) s.bollards = true;
  if (o.no_bollards_opt->count() > 0) s.bollards = false;
  if (o.controller_opt->count() > 0) s.controller = parse_controller(o.controller);
  if (o.footprint_opt->count() > 0) s.footprint = o.footprint;
  if (o.motor_noise_opt->count() > 0) s.motor_noise = o.motor_noise;
  if (std::string problem = sim::validate(s); !problem.empty()) {
    throw std::invalid_argument(problem);
  }
  return s;
}

void add_scenario_flags(CLI::App* sub, ScenarioFlags& f) {
  const sim::Scenario d;
  auto dflt = [](auto value) { return " (default " + nlohmann::json(value).dump() + ")"; };
  sub->add_option("--scenario", f.scenario_file, "Scenario JSON file (keys: docs/scenario.md)")
      ->type_name("FILE.json");
  f.groups_opt =
      sub->add_option("--groups", f.groups, "Number of groups" + dflt(d.groups))->type_name("G");
  f.robots_opt = sub->add_option("--robots-per-group", f.robots_per_group,
                                 "Robots in each group" + dflt(d.robots_per_group))
                     ->type_name("N");
  f.arena_opt = sub->add_option("--arena", f.arena, "Side of the square arena, cm" + dflt(d.arena))
                    ->type_name("CM");
  f.duration_opt = sub->add_option("--duration", f.duration,
                                   "Simulated seconds, a multiple of 0.1" + dflt(d.duration))
                       ->type_name("S");
  // Two plain flags rather than CLI11's "!--no-bollards", which --help shows as
  // "--no-bollards{false}".
  f.bollards_opt = sub->add_flag("--bollards", f.bollards, "One fixed bollard per group");
  f.no_bollards_opt =
      sub->add_flag("--no-bollards", f.no_bollards,
                    "No bollards (the default; overrides a scenario file's \"bollards\": true)")
          ->excludes(f.bollards_opt);
  f.controller_opt =
      sub->add_option("--controller", f.controller,
                      "Wheel speeds in [-1, 1] for readings 0, 1, 2 (default: the paper's best)")
          ->type_name("vl0,vr0,vl1,vr1,vl2,vr2");
  sub->add_option("--seed", f.seed, "Seed of placement and motor noise (default 1)")
      ->type_name("K");
  f.footprint_opt = sub->add_option("--footprint", f.footprint,
                                    "Camera pixel half-width in units of the pixel pitch; 0 = "
                                    "ideal ray" +
                                        dflt(d.footprint))
                        ->type_name("F");
  f.motor_noise_opt =
      sub->add_option("--motor-noise", f.motor_noise,
                      "Wheel speed factor uniform in [1 - X, 1 + X)" + dflt(d.motor_noise))
          ->type_name("X");
}

}  // namespace swarmgrid::cli

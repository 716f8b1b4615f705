#pragma once

// The scenario flags shared by `swarmgrid simulate` and `swarmgrid render`: --scenario FILE,
// --groups, --robots-per-group, --arena, --duration, --bollards/--no-bollards, --controller,
// --seed, --footprint, --motor-noise. Defaults, then the file, then each flag given.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/scenario.h"

namespace swarmgrid::cli {

struct ScenarioFlags {
  std::string scenario_file;
  int groups = 0;
  int robots_per_group = 0;
  double arena = 0;
  double duration = 0;
  bool bollards = false;
  bool no_bollards = false;
  std::string controller;
  std::string seed = "1";
  double footprint = 0;
  double motor_noise = 0;

  CLI::Option* groups_opt = nullptr;
  CLI::Option* robots_opt = nullptr;
  CLI::Option* arena_opt = nullptr;
  CLI::Option* duration_opt = nullptr;
  CLI::Option* bollards_opt = nullptr;
  CLI::Option* no_bollards_opt = nullptr;
  CLI::Option* controller_opt = nullptr;
  CLI::Option* footprint_opt = nullptr;
  CLI::Option* motor_noise_opt = nullptr;
};

// Registers the flags on `sub`, bound to `flags` (which must outlive the parse).
void add_scenario_flags(CLI::App* sub, ScenarioFlags& flags);
// The scenario the flags describe; throws InputError / std::invalid_argument with one sentence.
sim::Scenario build_scenario(const ScenarioFlags& flags);
// Comma-separated numbers ("1,-0.5,2"); throws InputError(usage) for any token that is not one.
std::vector<double> parse_number_list(const std::string& text, const std::string& usage);
// --seed as a plain decimal (CLI11 would wrap "-1" around to 2^64 - 1).
uint64_t parse_seed(const std::string& text);

}  // namespace swarmgrid::cli

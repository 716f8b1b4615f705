// libFuzzer target: the production scenario parser (search/scenario_json.cpp), as a worker
// applies a JOB's scenario and `swarmgrid simulate --scenario` reads a file. Only
// std::invalid_argument may escape; an accepted scenario must round-trip through JSON.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "search/scenario_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json json = nlohmann::json::parse(data, data + size, nullptr, false);
  if (json.is_discarded()) return 0;
  swarmgrid::sim::Scenario scenario;
  try {
    scenario = swarmgrid::scenario_from_json(json);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const nlohmann::json canonical = swarmgrid::scenario_to_json(scenario);
  const swarmgrid::sim::Scenario back = swarmgrid::scenario_from_json(canonical);  // must not throw
  if (swarmgrid::scenario_to_json(back) != canonical) {
    std::fprintf(stderr, "scenario_to_json does not round-trip:\n%s\n%s\n",
                 canonical.dump().c_str(), swarmgrid::scenario_to_json(back).dump().c_str());
    std::abort();
  }
  (void)swarmgrid::scenario_to_ordered_json(scenario);
  return 0;
}

// libFuzzer target: the production spec parser (search/spec_reader.cpp) on arbitrary JSON text. The
// parser may only throw std::invalid_argument; an accepted spec must round-trip through
// spec_to_json, and its first and last jobs must be computable.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "search/spec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json json = nlohmann::json::parse(data, data + size, nullptr, false);
  if (json.is_discarded()) return 0;
  swarmgrid::Spec spec;
  try {
    spec = swarmgrid::parse_spec(json, "fuzz");
  } catch (const std::invalid_argument&) {
    return 0;  // refused with a sentence: fine
  }
  const nlohmann::json canonical = swarmgrid::spec_to_json(spec);
  const swarmgrid::Spec back = swarmgrid::parse_spec(canonical);  // must not throw
  if (swarmgrid::spec_to_json(back) != canonical) {
    std::fprintf(stderr, "spec_to_json does not round-trip:\n%s\n%s\n", canonical.dump().c_str(),
                 swarmgrid::spec_to_json(back).dump().c_str());
    std::abort();
  }
  if (const std::string change = swarmgrid::spec_change_error(spec, back); !change.empty()) {
    std::fprintf(stderr, "a spec differs from its own canonical form: %s\n", change.c_str());
    std::abort();
  }
  const nlohmann::json shown = swarmgrid::spec_show_json(spec);
  (void)swarmgrid::parse_spec(shown);  // its own cells/jobs totals must check out
  if (spec.jobs() > 0) {
    for (int64_t index : {int64_t{0}, spec.jobs() - 1}) {
      const swarmgrid::Job job = swarmgrid::job_at(spec, index);
      (void)swarmgrid::job_key(spec, job);
      (void)swarmgrid::job_scenario(spec, job);
    }
  }
  return 0;
}

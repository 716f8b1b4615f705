// make_strategy, restore_strategy and state_summary: the method name picks the strategy.

#include <stdexcept>

#include "strategy/methods.h"
#include "strategy/shared_state.h"
#include "strategy/strategy.h"

namespace swarmgrid::strategy {

using nlohmann::json;

std::unique_ptr<Strategy> make_strategy(const json& method, const Box& box,
                                        const SeedRange& seeds) {
  detail::SharedState common = detail::make_shared_state(method, box, seeds);
  if (common.method == "random") return detail::make_random(std::move(common), method);
  if (common.method == "cmaes") return detail::make_cmaes(std::move(common), method);
  if (common.method == "race") return detail::make_race(std::move(common), method);
  throw std::invalid_argument("method key name must be one of cmaes, race, random (got \"" +
                              common.method + "\").");
}

std::unique_ptr<Strategy> restore_strategy(const json& state) {
  if (!state.is_object() || !state.contains("method") || !state["method"].is_string()) {
    throw std::invalid_argument("a strategy state must be an object with a method name.");
  }
  const std::string method = state["method"].get<std::string>();
  try {
    if (method == "random") return detail::restore_random(state);
    if (method == "cmaes") return detail::restore_cmaes(state);
    if (method == "race") return detail::restore_race(state);
  } catch (const json::exception& e) {
    throw std::invalid_argument("the stored " + method + " state is damaged (" + e.what() + ").");
  }
  throw std::invalid_argument("strategy state has unknown method \"" + method + "\".");
}

json state_summary(const json& state) {
  return restore_strategy(state)->summary();
}

}  // namespace swarmgrid::strategy

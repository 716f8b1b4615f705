#pragma once

// The three methods (strategy.h documents each): a new one from its method object and the
// shared state make_shared_state read, or one restored from its state().

#include <memory>
#include <nlohmann/json.hpp>

#include "strategy/shared_state.h"
#include "strategy/strategy.h"

namespace swarmgrid::strategy::detail {

std::unique_ptr<Strategy> make_random(SharedState state, const nlohmann::json& method);
std::unique_ptr<Strategy> make_cmaes(SharedState state, const nlohmann::json& method);
std::unique_ptr<Strategy> make_race(SharedState state, const nlohmann::json& method);
std::unique_ptr<Strategy> restore_random(const nlohmann::json& state);
std::unique_ptr<Strategy> restore_cmaes(const nlohmann::json& state);
std::unique_ptr<Strategy> restore_race(const nlohmann::json& state);

}  // namespace swarmgrid::strategy::detail

#pragma once

// The strategies' values as JSON that reads back bit for bit: doubles (finite only, written
// as the shortest decimal that reads back exactly), 64-bit seeds as decimal strings, the
// generator's state as hex words, and batches and incumbents as the state stores them.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "numeric/rng.h"
#include "strategy/strategy.h"

namespace swarmgrid::strategy::detail {

// Throws std::logic_error on a non-finite number: a state must read back.
nlohmann::json doubles_to_json(const std::vector<double>& v);
std::vector<double> doubles_from_json(const nlohmann::json& j);

nlohmann::json u64_to_json(uint64_t v);
uint64_t u64_from_json(const nlohmann::json& j);

nlohmann::json rng_to_json(const numeric::Rng& rng);
// Throws std::invalid_argument unless `j` is four hex words.
numeric::Rng rng_from_json(const nlohmann::json& j);

nlohmann::json batch_to_json(const Batch& b);
Batch batch_from_json(const nlohmann::json& j);

nlohmann::json incumbent_to_json(const Incumbent& in);
Incumbent incumbent_from_json(const nlohmann::json& j);

}  // namespace swarmgrid::strategy::detail

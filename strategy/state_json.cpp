#include "strategy/state_json.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace swarmgrid::strategy::detail {

using nlohmann::json;

json doubles_to_json(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) throw std::logic_error("a strategy state holds a non-finite number.");
  }
  return json(v);
}

std::vector<double> doubles_from_json(const json& j) {
  return j.get<std::vector<double>>();
}

// Seeds and ids are written as decimal strings: exact in every JSON reader.
json u64_to_json(uint64_t v) {
  return std::to_string(v);
}

uint64_t u64_from_json(const json& j) {
  return std::stoull(j.get<std::string>());
}

json rng_to_json(const numeric::Rng& rng) {
  static const char* digits = "0123456789abcdef";
  json words = json::array();
  for (uint64_t v : rng.state()) {
    std::string s(16, '0');
    for (int i = 15; i >= 0; --i, v >>= 4) s[i] = digits[v & 15];
    words.push_back(s);
  }
  return words;
}

numeric::Rng rng_from_json(const json& j) {
  if (!j.is_array() || j.size() != 4) throw std::invalid_argument("bad rng in state.");
  numeric::Rng::State words{};
  for (size_t i = 0; i < 4; ++i) words[i] = std::stoull(j[i].get<std::string>(), nullptr, 16);
  return numeric::Rng::from_state(words);
}

json batch_to_json(const Batch& b) {
  json seeds = json::array();
  for (uint64_t s : b.seeds) seeds.push_back(u64_to_json(s));
  json candidates = json::array();
  for (const auto& c : b.candidates) candidates.push_back(doubles_to_json(c));
  return {{"index", b.index},       {"generation", b.generation}, {"phase", b.phase},
          {"ids", b.candidate_ids}, {"candidates", candidates},   {"seeds", seeds}};
}

Batch batch_from_json(const json& j) {
  Batch b;
  b.index = j.at("index").get<int64_t>();
  b.generation = j.at("generation").get<int64_t>();
  b.phase = j.at("phase").get<std::string>();
  b.candidate_ids = j.at("ids").get<std::vector<int64_t>>();
  for (const auto& c : j.at("candidates")) b.candidates.push_back(doubles_from_json(c));
  for (const auto& s : j.at("seeds")) b.seeds.push_back(u64_from_json(s));
  return b;
}

json incumbent_to_json(const Incumbent& in) {
  return {{"id", in.id},
          {"x", doubles_to_json(in.x)},
          {"seeds", in.seeds},
          {"mean_cost", in.mean_cost}};
}

Incumbent incumbent_from_json(const json& j) {
  Incumbent in;
  in.id = j.at("id").get<int64_t>();
  in.x = doubles_from_json(j.at("x"));
  in.seeds = j.at("seeds").get<int64_t>();
  in.mean_cost = j.at("mean_cost").get<double>();
  return in;
}

}  // namespace swarmgrid::strategy::detail

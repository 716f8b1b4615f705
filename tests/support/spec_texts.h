#pragma once

// Pieces of spec JSON that several tests write (no product headers: process-level tests use it).

#include <string>

namespace swarmgrid::test {

// The `"space"` key of a method search over all six wheel speeds, each in [-1, 1], as the
// six-parameter study searches them: a spec's text puts it between its other keys.
inline std::string all_wheels_space() {
  return R"("space": [{"field": "controller.vl0", "min": -1, "max": 1},
            {"field": "controller.vr0", "min": -1, "max": 1},
            {"field": "controller.vl1", "min": -1, "max": 1},
            {"field": "controller.vr1", "min": -1, "max": 1},
            {"field": "controller.vl2", "min": -1, "max": 1},
            {"field": "controller.vr2", "min": -1, "max": 1}],)";
}

}  // namespace swarmgrid::test

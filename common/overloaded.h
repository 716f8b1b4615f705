#pragma once

// The lambdas of one std::visit, one per alternative: std::visit(overloaded{[](const A&) {...},
// [](const B&) {...}}, v). A variant visited this way fails to compile when an alternative is
// added and not handled, which is what makes a new kind of search new code in known places.

namespace swarmgrid {

template <class... Ts>
struct overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
overloaded(Ts...) -> overloaded<Ts...>;

}  // namespace swarmgrid

#pragma once
// A run-time choice among the policies of one policy point: a std::variant of policy types, each
// with a `static constexpr std::string_view name`. Programs pick a policy by name (a command-line
// flag); the explorer sees one type. The policy points' own choices (StrategyChoice,
// CheckerChoice, FusionChoice, OptimizerChoice) add the point's call on top of this base.
//
//   StrategyChoice<UncertaintyGuidedPush, RandomPush> s("random");
//   s.get<RandomPush>().settings.only_uncertain = true;

#include <concepts>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

#include "clutterest/core/error.hpp"

namespace clutterest {

template <class T>
concept NamedPolicy = requires {
  { T::name } -> std::convertible_to<std::string_view>;
};

template <NamedPolicy... Ts>
struct Choice {
  static_assert(sizeof...(Ts) > 0, "Choice needs at least one policy");
  std::variant<Ts...> policy;

  Choice() = default;
  explicit Choice(std::string_view policy_name) : policy(make(policy_name)) {}
  template <class T>
    requires(std::is_same_v<T, Ts> || ...)
  explicit Choice(T p) : policy(std::move(p)) {}

  /// "a, b or c": the names this choice accepts.
  static std::string names() {
    std::string out;
    std::size_t i = 0;
    ((out += std::string(i == 0 ? "" : (i + 1 == sizeof...(Ts) ? " or " : ", ")) + std::string(Ts::name), ++i), ...);
    return out;
  }

  /// The default-constructed policy called `policy_name`; throws naming the accepted ones.
  static std::variant<Ts...> make(std::string_view policy_name) {
    std::variant<Ts...> out;
    const bool found = ((policy_name == Ts::name ? (out.template emplace<Ts>(), true) : false) || ...);
    CLUTTEREST_CHECK(found, "unknown policy '" + std::string(policy_name) + "' (expected " + names() + ")");
    return out;
  }

  std::string_view name() const {
    return std::visit([](const auto& p) -> std::string_view { return std::decay_t<decltype(p)>::name; }, policy);
  }
  template <class T>
  bool holds() const {
    return std::holds_alternative<T>(policy);
  }
  /// The chosen policy as T (to set its settings); throws when another one is chosen.
  template <class T>
  T& get() {
    CLUTTEREST_CHECK(holds<T>(), "policy '" + std::string(name()) + "' is chosen, not '" + std::string(T::name) + "'");
    return std::get<T>(policy);
  }
  template <class T>
  const T& get() const {
    CLUTTEREST_CHECK(holds<T>(), "policy '" + std::string(name()) + "' is chosen, not '" + std::string(T::name) + "'");
    return std::get<T>(policy);
  }
  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), policy);
  }
};

}  // namespace clutterest

#pragma once
// A run-time choice among the policies of one policy point: a std::variant of policy types, each
// with a `static constexpr std::string_view name`. Programs pick a policy by name (a command-line
// flag); the explorer sees one type. The policy points' own choices (StrategyChoice,
// CheckerChoice, FusionChoice, OptimizerChoice) add the point's call on top of this base.
//
// A policy may also declare a display `label` and `presets()`: named settings of itself (a
// control, another reading of the paper) that a choice accepts as names of their own. Programs
// derive their flags, help texts and errors from `entries()`, so a policy added to a choice's type
// list reaches every program that offers the choice.
//
//   StrategyChoice<UncertaintyGuidedPush, RandomPush> s("random");
//   s.get<RandomPush>().settings.only_uncertain = true;
//   StrategyChoice<UncertaintyGuidedPush, RandomPush> f("guided-fig4");  // a preset of "guided"

#include <concepts>
#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "clutterest/core/error.hpp"

namespace clutterest {

template <class T>
concept NamedPolicy = requires {
  { T::name } -> std::convertible_to<std::string_view>;
};

/// A named setting of policy P: `apply` turns a default-constructed P into it.
template <class P>
struct Preset {
  std::string_view name;
  std::string_view label;  ///< what it is, for help texts and reports
  void (*apply)(P&);
};

/// P's display label: its `label` when it declares one, else its name.
template <NamedPolicy P>
constexpr std::string_view policy_label() {
  if constexpr (requires {
                  { P::label } -> std::convertible_to<std::string_view>;
                })
    return P::label;
  else
    return P::name;
}

/// P's presets (none unless it declares `static std::vector<Preset<P>> presets()`).
template <NamedPolicy P>
std::vector<Preset<P>> policy_presets() {
  if constexpr (requires {
                  { P::presets() } -> std::convertible_to<std::vector<Preset<P>>>;
                })
    return P::presets();
  else
    return {};
}

/// One name a choice accepts: a policy (preset empty) or one of its presets.
struct ChoiceEntry {
  std::string name;
  std::string label;
  std::string policy;     ///< the policy's own name
  std::size_t index = 0;  ///< the policy's place in the type list
  bool preset = false;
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

  /// Every accepted name in type-list order, each policy followed by its presets.
  static std::vector<ChoiceEntry> entries() {
    std::vector<ChoiceEntry> out;
    std::size_t i = 0;
    (add_entries<Ts>(out, i++), ...);
    return out;
  }
  /// The accepted names (entries() order): the values of a program's flag.
  static std::vector<std::string> flags() {
    std::vector<std::string> out;
    for (const ChoiceEntry& e : entries()) out.push_back(e.name);
    return out;
  }
  /// "a, b or c": the names this choice accepts.
  static std::string names() {
    const std::vector<std::string> f = flags();
    std::string out;
    for (std::size_t i = 0; i < f.size(); ++i) out += (i == 0 ? "" : (i + 1 == f.size() ? " or " : ", ")) + f[i];
    return out;
  }
  /// "a (label of a), b (label of b), ...": a flag's help text.
  static std::string help() {
    std::string out;
    for (const ChoiceEntry& e : entries())
      out += (out.empty() ? "" : ", ") + e.name + (e.label == e.name ? "" : " (" + e.label + ")");
    return out;
  }

  /// The policy or preset called `policy_name` (a preset applied to a default-constructed policy);
  /// throws naming the accepted ones.
  static std::variant<Ts...> make(std::string_view policy_name) {
    std::variant<Ts...> out;
    const bool found = (make_as<Ts>(policy_name, out) || ...);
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

 private:
  template <class T>
  static void add_entries(std::vector<ChoiceEntry>& out, std::size_t index) {
    out.push_back({std::string(T::name), std::string(policy_label<T>()), std::string(T::name), index, false});
    for (const Preset<T>& p : policy_presets<T>())
      out.push_back({std::string(p.name), std::string(p.label), std::string(T::name), index, true});
  }
  template <class T>
  static bool make_as(std::string_view n, std::variant<Ts...>& out) {
    if (n == T::name) {
      out.template emplace<T>();
      return true;
    }
    for (const Preset<T>& p : policy_presets<T>()) {
      if (n != p.name) continue;
      p.apply(out.template emplace<T>());
      return true;
    }
    return false;
  }
};

}  // namespace clutterest

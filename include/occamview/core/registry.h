#pragma once
// A registry of strategies keyed by their config name: view selectors, detectors, path planners,
// proxy localisations. Each kind has one registry; a strategy is registered by one line in its
// kind's registration function (e.g. selection/selector_registry.cpp), and everything that names
// strategies (config validation, --print-config, the CLI's help, the Python API) reads the names
// from here, so no list of names is ever copied.

#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "occamview/core/error.h"

namespace occamview {

template <typename Product, typename Setup>
class Registry {
 public:
  using ProductType = Product;
  using SetupType = Setup;
  using Factory = std::function<std::unique_ptr<Product>(const Setup&)>;
  /// A strategy's own check of its settings, before anything is built (e.g. the external detector
  /// needs detector.command): ConfigError naming the setting. Empty: nothing to check.
  using Check = std::function<void(const Setup&)>;
  struct Entry {
    std::string name;
    std::string description;  ///< one line, shown by --print-config
    Factory make;
    Check check;
  };

  /// `field` is the config key that names the strategy (e.g. "method"); `what` says what the
  /// strategies are in an error ("a known selector"; empty: "one of").
  Registry(std::string field, std::string what) : field_(std::move(field)), what_(std::move(what)) {}

  /// Adds a strategy. A name registered twice is a programming error (ConfigError). Registries
  /// are filled before episodes run (the built-ins when the registry is first used, a program's
  /// own strategies at its start); adding while another thread reads one is a data race.
  void add(std::string name, std::string description, Factory make, Check check = {}) {
    if (contains(name)) throw ConfigError(field_ + ": '" + name + "' is registered twice");
    entries_.push_back({std::move(name), std::move(description), std::move(make), std::move(check)});
  }

  bool contains(const std::string& name) const { return find(name) != nullptr; }

  /// Throws ConfigError "field: 'name' is not WHAT (a | b | c)", or "… is not one of a | b | c"
  /// when `what` is empty, when `name` is not registered.
  void check(const std::string& name) const {
    if (contains(name)) return;
    throw ConfigError(field_ + ": '" + shownValue(name) + "' is not " +
                      (what_.empty() ? "one of " + namesText() : what_ + " (" + namesText() + ")"));
  }

  /// check(name), then the strategy's own check of `setup` (config validation runs it, so a
  /// missing setting is said before an episode starts).
  void validate(const std::string& name, const Setup& setup) const {
    check(name);
    if (const Entry* e = find(name); e->check) e->check(setup);
  }

  /// The strategy `name` made from `setup` (check()'s error when unknown).
  std::unique_ptr<Product> create(const std::string& name, const Setup& setup) const {
    check(name);
    return find(name)->make(setup);
  }

  /// Names in registration order.
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : entries_) out.push_back(e.name);
    return out;
  }
  /// "a | b | c", the form config docs and errors use.
  std::string namesText() const {
    std::string s;
    for (const auto& e : entries_) s += (s.empty() ? "" : " | ") + e.name;
    return s;
  }
  const std::vector<Entry>& entries() const { return entries_; }
  const std::string& field() const { return field_; }

 private:
  const Entry* find(const std::string& name) const {
    for (const auto& e : entries_)
      if (e.name == name) return &e;
    return nullptr;
  }
  std::string field_, what_;
  std::vector<Entry> entries_;
};

}  // namespace occamview

/// One registration line, for a strategy whose factory is defined in its own file: declares
/// `factory` with the registry's types, std::unique_ptr<Product> factory(const Setup&), in the
/// enclosing namespace, and adds it to `registry` under `name`. The built-in strategies are
/// registered by such lines inside their kind's registry function; a program or plug-in of its
/// own uses the same line in a function it calls before running episodes (examples/cpp,
/// docs/extending.md), e.g. OCCAMVIEW_REGISTER(occamview::selectorRegistry(), "mine", makeMine, "...").
#define OCCAMVIEW_REGISTER(registry, name, factory, doc)                                                  \
  {                                                                                                       \
    using OccamviewRegistry_ = std::remove_cvref_t<decltype(registry)>;                                   \
    std::unique_ptr<OccamviewRegistry_::ProductType> factory(const OccamviewRegistry_::SetupType& setup); \
    (registry).add(name, doc, factory);                                                                   \
  }

/// The same with the strategy's own check of its settings, `void checker(const Setup&)`, defined
/// in its file too (Registry::validate runs it when a config is validated).
#define OCCAMVIEW_REGISTER_CHECKED(registry, name, factory, checker, doc)                                 \
  {                                                                                                       \
    using OccamviewRegistry_ = std::remove_cvref_t<decltype(registry)>;                                   \
    std::unique_ptr<OccamviewRegistry_::ProductType> factory(const OccamviewRegistry_::SetupType& setup); \
    void checker(const OccamviewRegistry_::SetupType& setup);                                             \
    (registry).add(name, doc, factory, checker);                                                          \
  }

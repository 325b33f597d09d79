#pragma once
// The base of a policy whose parameters are one config struct (the registrations, the global
// estimators): made from the defaults or from a config, and `config` stays public, so a
// caller can adjust one parameter after construction (icp.config.max_iterations = 30).

#include <utility>

namespace drl {

template <class Config>
struct Configured {
  Config config;

  Configured() = default;
  explicit Configured(Config c) : config(std::move(c)) {}
};

}  // namespace drl

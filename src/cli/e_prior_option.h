// --e-prior paper|uniform|MEAN,SD with --e-min/--e-max: the prior of the Oswald
// factor e (model::ModelOptions, docs/model.md "Prior of e").
#pragma once

#include <CLI/CLI.hpp>

#include <sstream>
#include <string>

#include "internal/text.h"
#include "ste/model/model_options.h"
#include "thrust_level_options.h"

namespace ste::cli {

struct EPriorCli {
  std::string prior;  // empty: the default
  CLI::Option* e_min = nullptr;
  CLI::Option* e_max = nullptr;
};

inline void AddEPriorOptions(CLI::App& app, model::ModelOptions* m, EPriorCli* c) {
  app.add_option("--e-prior", c->prior,
                 "Prior of e: MEAN,SD (Normal truncated to [--e-min, --e-max]; default " +
                     model::ModelOptions().EPriorText() +
                     "), uniform (flat on [--e-min, --e-max]) or paper (the paper's Uniform(0.85, 0.99))");
  c->e_min = app.add_option("--e-min", m->e_min, "Lower bound of the prior of e")->capture_default_str();
  c->e_max = app.add_option("--e-max", m->e_max, "Upper bound of the prior of e")->capture_default_str();
}

// After parsing: the prior into *m. False with *why (a usage error) on a bad value.
inline bool ApplyEPriorOptions(const EPriorCli& c, model::ModelOptions* m, std::string* why) {
  if (c.prior.empty()) return true;
  if (c.prior == "uniform") {
    m->e_prior_sd = 0.0;
    return true;
  }
  if (c.prior == "paper") {
    const double lo = m->e_min, hi = m->e_max;
    m->UsePaperEPrior();
    if (c.e_min && c.e_min->count()) m->e_min = lo;  // explicit bounds still win
    if (c.e_max && c.e_max->count()) m->e_max = hi;
    return true;
  }
  const auto parts = internal::Split(c.prior, ',');
  double mean = 0, sd = 0;
  if (parts.size() != 2 || !ParseFiniteNumber(parts[0], &mean) || !ParseFiniteNumber(parts[1], &sd) ||
      !(sd > 0 && sd <= 0.5) || !(mean >= m->e_min && mean <= m->e_max)) {
    std::ostringstream s;
    s << "--e-prior " << c.prior << ": expected paper, uniform or MEAN,SD with SD in (0, 0.5] and MEAN within ["
      << m->e_min << ", " << m->e_max << "] (--e-min, --e-max)";
    *why = s.str();
    return false;
  }
  m->e_prior_mean = mean;
  m->e_prior_sd = sd;
  return true;
}

}  // namespace ste::cli

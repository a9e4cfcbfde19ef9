// The run's settings, each declared once in one table: the `simulate` statement, the
// command line's options, validation and the summaries (text, JSON, MAT) all read it.
#pragma once

#include "core/params.hpp"
#include "core/solvers/solver.hpp"

#include <string>
#include <vector>

namespace terminus {

struct SimulationSettings {
  double start = 0.0;
  double stop = 10.0;
  std::string solver = "ode45";
  SolverOptions solver_options;
  double log_step = 0.0;  // 0: log every accepted step; otherwise a grid start + i*log_step (and stop)
};

enum class SettingKind {
  number,  // a real number in `range`
  count,   // a whole number in `range`
  solver,  // a solver's name, from the solver registry
};

// One setting. A setting that `solver_option` is read only by the solvers that list it in
// their registry entry; the others belong to every run.
struct Setting {
  const char* name;  // as `simulate` spells it; the command line's option is --name, '_' as '-'
  const char* help;  // one line; says what 0 means where 0 is allowed
  SettingKind kind;
  Range range;
  bool solver_option;
  double (*get)(const SimulationSettings&);
  void (*set)(SimulationSettings&, double);
};

// Every setting, in the order the help and the summaries list them.
const std::vector<Setting>& settings_table();
// nullptr for a name the table does not hold.
const Setting* find_setting(const std::string& name);
std::vector<std::string> setting_names();
// "--max-step" for max_step.
std::string option_name(const Setting& setting);
// "" when value is allowed, else what is wrong: "must be positive", "must be a whole number".
std::string setting_violation(const Setting& setting, double value);

// The settings a run with `s` reads: the run's own, then its solver's, in table order.
// Throws std::invalid_argument for an unknown solver.
std::vector<const Setting*> settings_used(const SimulationSettings& s);

// The chosen solver's own settings with their values, in table order: what every summary
// (text, JSON, MAT) reports of the solver. Throws std::invalid_argument for an unknown solver.
std::vector<std::pair<const Setting*, double>> solver_settings(const SimulationSettings& s);

// Checks the solver's name, every setting the run reads against its range, and stop > start, without
// constructing a solver. Throws std::invalid_argument that names the setting.
void validate(const SimulationSettings& s);

}  // namespace terminus

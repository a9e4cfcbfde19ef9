// A file's top level: its parameters, definitions and log lines, and the simulate
// statement, whose settings are read through the one settings table (core/settings.hpp).
#include "core/language/lowerer.hpp"
#include "core/solvers/solver.hpp"

#include <algorithm>

namespace terminus::language::detail {

LoadedDiagram Lowerer::lower(const Program& program) {
  LoadedDiagram out;
  Target target;
  target.diagram = &out.diagram;
  target_ = &target;
  network_ = &target;
  // A definition lowers to a block or two, as a rule (`x = y + 1`: a constant and a sum).
  out.diagram.reserve(static_cast<int>(std::min<size_t>(2 * program.definitions.size(), options_.max_blocks)));
  Scope& global = new_scope();
  global.definitions.reserve(program.definitions.size());
  global.values.reserve(program.definitions.size());
  for (const auto& p : program.params) {
    if (global.param_decls.count(p.name)) {
      error(p.location, "parameter '" + p.name + "' is declared twice");
      continue;
    }
    global.param_decls[p.name] = &p;
    global.param_locations[p.name] = p.location;
  }
  apply_overrides(global);
  define_all(global, program.definitions);
  for (const auto& [name, decl] : global.param_decls) {
    if (auto v = param_value(global, name, decl->location)) out.params[name] = *v;
  }
  lower_definitions(global, program.definitions);
  for (const auto& item : program.logs) log(global, item);
  resolve_pending(target);
  settings(global, program, out);
  out.names = std::move(names_);
  return out;
}

void Lowerer::log(Scope& global, const LogItem& item) {
  try {
    Value v = resolve(lower(*item.value, global, item.alias));
    if (v.kind == Value::Kind::poisoned) return;
    if (v.kind == Value::Kind::multi) fail(item.value->location, "cannot log something with several outputs (" + output_list(v) + "); log each");
    if (v.kind != Value::Kind::signal) fail(item.value->location, "only signals can be logged");
    std::string name = item.alias.empty() ? text_of(*item.value) : item.alias;
    try {
      target_->diagram->log(name, v.signal, item.value->location);
    } catch (const DiagramError& err) {
      for (const auto& d : err.diagnostics()) errors_.push_back(d);
    }
  } catch (const Abort&) {
  }
}

void Lowerer::settings(Scope& global, const Program& program, LoadedDiagram& out) {
  SimulationSettings& s = out.settings;
  for (const auto& setting : program.settings) {
    try {
      const std::string& n = setting.name;
      if (out.settings_given.count(n)) fail(setting.location, "setting '" + n + "' is given twice");
      out.settings_given.insert(n);
      const terminus::Setting* known = find_setting(n);
      if (!known) {
        std::string hint = closest_match(n, setting_names());
        misspelt(setting.location, "unknown setting '" + n + "'", hint);
      }
      if (known->kind == SettingKind::solver) {
        const Expr& v = *setting.value;
        if (v.kind == Expr::Kind::name && !global.param_decls.count(v.text)) s.solver = v.text;  // solver = ode4
        else if (auto p = constant_value(v, global); std::holds_alternative<std::string>(p)) s.solver = std::get<std::string>(p);
        else fail(v.location, "solver must be a name such as ode4 or ode45");
        if (!SolverRegistry::instance().find(s.solver)) {
          std::string hint = closest_match(s.solver, solver_names());
          misspelt(v.location, "unknown solver '" + s.solver + "'", hint);
        }
        continue;
      }
      if (known->kind == SettingKind::choice) {  // algebraic_loops = error
        const Expr& v = *setting.value;
        std::string word;
        if (v.kind == Expr::Kind::name && !global.param_decls.count(v.text)) word = v.text;
        else if (auto p = constant_value(v, global); std::holds_alternative<std::string>(p)) word = std::get<std::string>(p);
        if (const std::string why = known->apply(s, word); !why.empty()) fail(v.location, "setting '" + n + "' " + why);
        continue;
      }
      Matrix m = constant_matrix(*setting.value, global, ("setting '" + n + "'").c_str());
      if (m.rows() != 1 && m.cols() != 1) fail(setting.value->location, "setting '" + n + "' must be a number or a vector");
      const Vector v = m.reshaped();
      if (const std::string why = known->apply(s, v, setting.value->location); !why.empty())
        fail(setting.value->location, "setting '" + n + "' " + why);
    } catch (const Abort&) {
    }
  }
}

}  // namespace terminus::language::detail

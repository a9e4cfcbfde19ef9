#include "core/codegen/generate.hpp"

#include "core/codegen/model_text.hpp"
#include "core/codegen/model_writer.hpp"
#include "core/codegen/shipped_files.hpp"
#include "core/output/csv_writer.hpp"
#include "core/solvers/butcher_tableau.hpp"
#include "core/solvers/solver.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <set>
#include <stdexcept>

namespace terminus {

namespace {

// The body of @MODEL@_model::step(): RungeKuttaSolver::fixed_step() on the tableau, its sums as
// RungeKuttaSolver::combine() makes them (x + (h w_0) k_0 + (h w_1) k_1 + ..., left to right,
// zero weights left out), its stages at t + c_i h, its grid from Solver::next_grid_time().
std::string step_code(const ButcherTableau& tableau, Index n) {
  auto sum = [&](const std::vector<double>& weights, int stages, const std::string& out) {
    std::string code = "  {\n", terms;
    for (int j = 0; j < stages; ++j) {
      if (weights[static_cast<size_t>(j)] == 0.0) continue;
      code += "    const double c" + std::to_string(j) + " = h * " + literal(weights[static_cast<size_t>(j)]) + ";\n";
      terms += " + c" + std::to_string(j) + " * k_[" + std::to_string(j) + "][k]";
    }
    return code + "    for (int k = 0; k < " + std::to_string(n) + "; ++k) " + out + "[k] = x_[k]" + terms + ";\n  }\n";
  };
  std::string code = "  if (status != 0) return status;\n  if (time >= stop_time) return 0;  // at the end already\n";
  code += "  const double t_next = next_grid_time();\n  const double h = t_next - time;\n";
  for (int i = 1; i < tableau.stages(); ++i) {
    code += "  // stage " + std::to_string(i + 1) + ", at t + " + literal(tableau.c[static_cast<size_t>(i)]) + " h\n";
    code += sum(tableau.a[static_cast<size_t>(i)], i, "stage_");
    code += "  if (derivatives(time + " + literal(tableau.c[static_cast<size_t>(i)]) + " * h, stage_, k_[" + std::to_string(i) + "]) != 0) return status;\n";
  }
  code += "  // the step's end, in place: each element of x is read before it is written\n";
  code += sum(tableau.b, tableau.stages(), "x_");
  code += "  time = t_next;\n  if (derivatives(time, x_, k_[0]) != 0) return status;\n  return outputs(time, x_);\n";
  return code;
}

std::string include_lines(const std::set<std::string>& includes) {
  std::string text;
  for (const std::string& h : includes) text += "#include " + (h[0] == '<' ? h : "\"" + h + "\"") + "\n";
  return text;
}

// What generated code does not do yet: a located error for each block that needs it.
void check_supported(const CompiledDiagram& d) {
  std::vector<Diagnostic> unsupported;
  for (int b : d.algebraic_blocks())
    unsupported.push_back({d.diagram().block(b).info.location, d.describe_block(b) + " is an algebraic unknown; generated code solves no algebraic loop"});
  for (int b = 0; b < d.diagram().size(); ++b)
    if (d.sample_time(b).is_discrete())
      unsupported.push_back({d.diagram().block(b).info.location, d.describe_block(b) + " has a discrete rate; generated code has no sample hits yet"});
  if (!unsupported.empty()) throw DiagramError(unsupported);
}

// Every node's code, in the engine's order: dx/dt's (those on t alone first), then the outputs'.
void write_nodes(ModelWriter& w, CompiledDiagram& d, ModelText& m) {
  std::set<std::pair<int, int>> scheduled;
  const auto& schedule = d.derivative_schedule();
  for (int i = 0; i < static_cast<int>(schedule.size()); ++i) {
    const CompiledDiagram::Step& s = schedule[static_cast<size_t>(i)];
    scheduled.insert({s.block_id, s.order});
    const bool on_t_alone = i < d.time_only_node_count();
    w.section(on_t_alone ? ModelWriter::Section::time_only : ModelWriter::Section::derivatives);
    (on_t_alone ? m.time_only : m.derivatives) += w.node({s.block_id, s.order});
  }
  w.section(ModelWriter::Section::derivatives);
  for (int b : d.stateful_blocks()) {
    m.derivatives += w.state_derivative(b);
    m.default_params += w.initial_state(b);
  }
  // What a failed evaluation reports: the first signal dx/dt needs, in order, holding NaN or Inf.
  std::set<std::string> checked;
  for (const CompiledDiagram::Step& s : schedule)
    for (int p = 0; p < d.diagram().block(s.block_id).block->output_count(); ++p) {
      const SignalRef ref{s.block_id, p, s.order};
      const std::string buffer = w.buffer(ref);
      if (buffer[0] == '(' || !checked.insert(buffer).second) continue;  // a state, checked before; a signal written once for two
      m.non_finite += "  for (long k = 0; k < " + std::to_string(d.shape(ref).size()) + "; ++k)\n    if (!std::isfinite(" + buffer + "[k])) return fault(" +
                      quoted(d.describe_block(s.block_id)) + ", " + quoted(d.diagram().signal_name(ref) + " holds NaN or Inf") + ");\n";
    }
  w.section(ModelWriter::Section::outputs);
  for (const CompiledDiagram::Node& n : d.evaluation_order())
    if (!scheduled.count({n.block, n.order})) m.outputs += w.node(n);
}

// The logged signals, members of the model under their logged names (not the model's own
// names, nor its buffers' and blocks' members: s3_0, b7_lu, c0_0, x_, ...), copied after the outputs.
std::vector<std::string> write_logged(ModelWriter& w, const CompiledDiagram& d, ModelText& m, std::vector<LogChannel>& channels) {
  const std::set<std::string> reserved{"time", "stop_time", "status", "fault_block", "fault_message", "fault_time", "step_size", "start_time",
                                       "state_size", "initialize", "step", "derivatives", "outputs", "fault", "next_grid_time", "zeros"};
  auto taken = [&](const std::string& name) {
    const bool like_a_buffer = name.size() > 1 && std::strchr("sbc", name[0]) && std::isdigit(static_cast<unsigned char>(name[1]));
    return reserved.count(name) || name.back() == '_' || like_a_buffer;
  };
  std::vector<std::string> members;
  w.section(ModelWriter::Section::outputs);
  for (const LoggedSignal& l : d.diagram().logs()) {
    const Shape shape = d.shape(l.signal);
    std::string member = identifier(l.name);
    while (taken(member) || std::count(members.begin(), members.end(), member)) member = "logged_" + member;
    members.push_back(member);
    channels.push_back({l.name, shape, l.signal, {}});
    const std::string zero = fixed_size(shape) ? eigen_type(shape) + "::Zero()" : "Eigen::MatrixXd::Zero(" + std::to_string(shape.rows) + ", " + std::to_string(shape.cols) + ")";
    m.logged += "  " + eigen_type(shape) + " " + member + " = " + zero + ";  // " + l.name + "\n";
    m.outputs += "  " + copy_code("this->" + member + ".data()", w.buffer(l.signal), shape.size()) + "\n";
  }
  return members;
}

// NAME_params, each state's initial value, and x(0) from it.
void write_initial_values(const ModelWriter& w, CompiledDiagram& d, ModelText& m) {
  for (const auto& v : w.initial_values()) {
    const std::string rows = std::to_string(v.shape.rows), cols = std::to_string(v.shape.cols);
    m.params += "  " + eigen_type(v.shape) + " " + v.member + (fixed_size(v.shape) ? "" : " = Eigen::MatrixXd(" + rows + ", " + cols + ")") + ";  // " +
                d.describe_block(v.block) + "\n";
    if (!fixed_size(v.shape))
      m.initial_state += "  if (p." + v.member + ".rows() != " + rows + " || p." + v.member + ".cols() != " + cols + ") return fault(\"@MODEL@_params\", \"params." +
                         v.member + " is not " + v.shape.str() + "\");\n";
    m.initial_state += "  std::copy(p." + v.member + ".data(), p." + v.member + ".data() + " + std::to_string(v.shape.size()) + ", x_ + " +
                       std::to_string(d.context(v.block).state_offset(StatePort{v.state})) + ");\n";
  }
}

}  // namespace

std::vector<GeneratedFile> generate_code(CompiledDiagram& d, const SimulationSettings& settings, const std::string& name,
                                         const std::string& source) {
  const SolverInfo& solver = solver_info(settings.solver);
  if (!solver.tableau || solver.adaptive)
    throw std::invalid_argument("generated code steps with a fixed-step explicit Runge-Kutta method (ode1, ode2, ode3, ode4, ode5, ode8); " +
                                settings.solver + " is not one: give --solver");
  check_supported(d);
  // The engine's own first evaluation: the constants' values, and every block prepared.
  Vector x0, xdot(d.state_size());
  d.initial_state(x0);
  d.evaluate(settings.start, x0.data(), xdot.data());

  ModelText m;
  m.name = name;
  m.source = source.empty() ? "a diagram" : source;
  m.state_size = d.state_size();
  m.state_buffer_size = std::max<Index>(d.state_size(), 1);
  m.stages = solver.tableau->stages();
  m.step = settings.solver_options.step;
  m.start = settings.start;
  m.step_code = step_code(*solver.tableau, d.state_size());
  ModelWriter w(d);
  write_nodes(w, d, m);
  std::vector<LogChannel> channels;
  const std::vector<std::string> logged = write_logged(w, d, m, channels);
  if (!w.problems().empty()) throw DiagramError(w.problems());
  write_initial_values(w, d, m);
  m.constants = w.constant_definitions();
  m.locals = w.local_declarations();
  m.buffers = w.buffer_declarations();
  m.members = w.member_declarations();
  std::set<std::string> includes{"<Eigen/Core>", "<algorithm>", "<array>", "<cmath>", "<limits>", "<memory>"};
  includes.insert(w.includes().begin(), w.includes().end());
  m.includes = include_lines(includes);

  std::vector<GeneratedFile> files{{name + ".hpp", model_header(m)},
                                   {name + ".cpp", model_source(m)},
                                   {name + "_main.cpp", driver_source(m, csv_header(channels), logged, settings)},
                                   {"CMakeLists.txt", cmake_lists(name, w.libraries())}};
  for (const std::string& h : includes) {
    if (h[0] == '<') continue;
    const std::string* shipped = shipped_file(h);
    if (!shipped) throw std::logic_error("generated code includes " + h + ", which is not shipped (cmake/embed_files.cmake)");
    files.push_back({h, *shipped});
  }
  return files;
}

}  // namespace terminus

#include "core/codegen/generate.hpp"

#include "core/codegen/driver_code.hpp"
#include "core/codegen/model_writer.hpp"
#include "core/codegen/shipped_files.hpp"
#include "core/output/csv_writer.hpp"
#include "core/solvers/butcher_tableau.hpp"
#include "core/solvers/solver.hpp"

#include <cctype>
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

// Two more spaces before each line.
std::string indent(const std::string& code) {
  std::string out = code.empty() ? "" : "  ";
  for (size_t i = 0; i < code.size(); ++i) out += code[i] == '\n' && i + 1 < code.size() ? "\n  " : std::string(1, code[i]);
  return out;
}

std::string include_lines(const std::set<std::string>& includes) {
  std::string text;
  for (const std::string& h : includes) text += "#include " + (h[0] == '<' ? h : "\"" + h + "\"") + "\n";
  return text;
}

}  // namespace

std::vector<GeneratedFile> generate_code(CompiledDiagram& d, const SimulationSettings& settings, const std::string& name,
                                         const std::string& source) {
  const SolverInfo& solver = solver_info(settings.solver);
  if (!solver.tableau || solver.adaptive)
    throw std::invalid_argument("generated code steps with a fixed-step explicit Runge-Kutta method (ode1, ode2, ode3, ode4, ode5, ode8); " +
                                settings.solver + " is not one: give --solver");
  const ButcherTableau& tableau = *solver.tableau;
  const double h = settings.solver_options.step;

  std::vector<Diagnostic> unsupported;
  for (int b : d.algebraic_blocks())
    unsupported.push_back({d.diagram().block(b).info.location, d.describe_block(b) + " is an algebraic unknown; generated code solves no algebraic loop"});
  for (int b = 0; b < d.diagram().size(); ++b)
    if (d.sample_time(b).is_discrete())
      unsupported.push_back({d.diagram().block(b).info.location, d.describe_block(b) + " has a discrete rate; generated code has no sample hits yet"});
  if (!unsupported.empty()) throw DiagramError(unsupported);

  // The engine's own first evaluation: the constants' values, and every block prepared.
  Vector x0, xdot(d.state_size());
  d.initial_state(x0);
  d.evaluate(settings.start, x0.data(), xdot.data());

  ModelWriter w(d);
  std::string time_only, rest, states, outputs, initial;
  std::set<std::pair<int, int>> scheduled;
  const auto& schedule = d.derivative_schedule();
  for (int i = 0; i < static_cast<int>(schedule.size()); ++i) {
    const CompiledDiagram::Step& s = schedule[static_cast<size_t>(i)];
    scheduled.insert({s.block_id, s.order});
    const bool on_t_alone = i < d.time_only_node_count();
    w.section(on_t_alone ? ModelWriter::Section::time_only : ModelWriter::Section::derivatives);
    (on_t_alone ? time_only : rest) += w.node({s.block_id, s.order});
  }
  w.section(ModelWriter::Section::derivatives);
  for (int b : d.stateful_blocks()) {
    states += w.state_derivative(b);
    initial += w.initial_state(b);
  }
  w.section(ModelWriter::Section::outputs);
  for (const CompiledDiagram::Node& n : d.evaluation_order())
    if (!scheduled.count({n.block, n.order})) outputs += w.node(n);

  // What a failed evaluation reports: the first signal dx/dt needs, in order, holding NaN or Inf.
  std::string non_finite;
  w.section(ModelWriter::Section::derivatives);
  for (const CompiledDiagram::Step& s : schedule) {
    const DiagramBlock& b = d.diagram().block(s.block_id);
    for (int p = 0; p < b.block->output_count(); ++p) {
      const SignalRef ref{s.block_id, p, s.order};
      const std::string buffer = w.buffer(ref);
      if (buffer[0] == '(' || d.shape(ref).sparse) continue;  // a state, checked before
      non_finite += "  for (long k = 0; k < " + std::to_string(d.shape(ref).size()) + "; ++k)\n    if (!std::isfinite(" + buffer +
                    "[k])) return fault(" + quoted(d.describe_block(s.block_id)) + ", " +
                    quoted(d.diagram().signal_name(ref) + " holds NaN or Inf") + ");\n";
    }
  }

  // The logged signals, members of the model under their logged names.
  // Not the model's own names, nor its buffers' and blocks' members (s3_0, b7_lu, c0_0, ...).
  const std::set<std::string> reserved{"time", "stop_time", "status", "fault_block", "fault_message", "fault_time", "step_size",
                                       "start_time", "state_size", "initialize", "step", "derivatives", "outputs", "fault",
                                       "next_grid_time", "zeros"};
  auto taken = [&](const std::string& m) {
    return reserved.count(m) || m.back() == '_' || (m.size() > 1 && (m[0] == 's' || m[0] == 'b' || m[0] == 'c') && std::isdigit(static_cast<unsigned char>(m[1])));
  };
  std::vector<LogChannel> channels;
  std::string logged_members, logged_copies;
  std::set<std::string> logged_names;
  std::vector<std::string> logged;
  w.section(ModelWriter::Section::outputs);
  for (const LoggedSignal& l : d.diagram().logs()) {
    const Shape shape = d.shape(l.signal);
    std::string member = identifier(l.name);
    while (taken(member) || logged_names.count(member)) member = "logged_" + member;
    logged_names.insert(member);
    logged.push_back(member);
    channels.push_back({l.name, shape, l.signal, {}});
    logged_members += "  " + eigen_type(shape) + " " + member + (fixed_size(shape) ? " = " + eigen_type(shape) + "::Zero()" : " = Eigen::MatrixXd::Zero(" + std::to_string(shape.rows) + ", " + std::to_string(shape.cols) + ")") + ";  // " + l.name + "\n";
    logged_copies += "  " + copy_code("this->" + member + ".data()", w.buffer(l.signal), shape.size()) + "\n";
  }
  if (!w.problems().empty()) throw DiagramError(w.problems());

  const Index n = std::max<Index>(d.state_size(), 1);
  std::string params;
  std::string copy_params;
  for (const auto& v : w.initial_values())
    params += "  " + eigen_type(v.shape) + " " + v.member +
              (fixed_size(v.shape) ? "" : " = Eigen::MatrixXd(" + std::to_string(v.shape.rows) + ", " + std::to_string(v.shape.cols) + ")") + ";  // " +
              d.describe_block(v.block) + "\n";
  // x(0) from the parameters: each state's initial value, where the block wrote it.
  for (const auto& v : w.initial_values()) {
    const std::string size = std::to_string(v.shape.size());
    if (!fixed_size(v.shape))
      copy_params += "  if (p." + v.member + ".rows() != " + std::to_string(v.shape.rows) + " || p." + v.member + ".cols() != " +
                     std::to_string(v.shape.cols) + ") return fault(\"@MODEL@_params\", \"params." + v.member + " is not " + v.shape.str() + "\");\n";
    copy_params += "  std::copy(p." + v.member + ".data(), p." + v.member + ".data() + " + size + ", x_ + " +
                   std::to_string(d.context(v.block).state_offset(StatePort{v.state})) + ");\n";
  }

  std::set<std::string> includes{"<Eigen/Core>", "<algorithm>", "<array>", "<cmath>", "<limits>", "<memory>"};
  includes.insert(w.includes().begin(), w.includes().end());
  std::vector<GeneratedFile> files;
  const std::string from = source.empty() ? "a diagram" : source;

  ModelText text{name, from, include_lines(includes), params, logged_members, w.buffer_declarations(), w.member_declarations(),
                 n, tableau.stages(), h, settings.start, d.state_size()};
  files.push_back({name + ".hpp", model_header(text)});
  std::string body = model_source_start(text) + w.constant_definitions() + "}  // namespace\n\n";
  body += "@MODEL@_params @MODEL@_default_params() {\n  @MODEL@_params p;\n" + initial + "  return p;\n}\n\n";
  body += "int @MODEL@_model::initialize(const @MODEL@_params& p) {\n  time = " + literal(settings.start) +
          ";\n  status = 0;\n  fault_block = fault_message = nullptr;\n  time_only_t_ = std::numeric_limits<double>::quiet_NaN();\n" + copy_params +
          "  if (derivatives(time, x_, k_[0]) != 0) return status;\n  return outputs(time, x_);\n}\n\n";
  body += "int @MODEL@_model::step() {\n" + step_code(tableau, d.state_size()) + "}\n\n";
  body += "int @MODEL@_model::derivatives(double t, const double* x, double* xdot) {\n  evaluation_time_ = t;\n" + w.local_declarations();
  if (!time_only.empty())
    body += "  if (!(t == time_only_t_)) {  // the nodes on t alone, unless computed at this t\n    time_only_t_ = std::numeric_limits<double>::quiet_NaN();\n" +
            indent(time_only) + "    time_only_t_ = t;\n  }\n";
  body += rest + states;
  body += "  for (long k = 0; k < " + std::to_string(d.state_size()) + "; ++k)\n    if (!std::isfinite(xdot[k])) goto not_finite;\n  return 0;\n";
  body += "not_finite:  // the first signal, in order, that holds NaN or Inf\n" + non_finite + "  return fault(\"the state derivative\", \"holds NaN or Inf\");\n}\n\n";
  body += "int @MODEL@_model::outputs(double t, const double* x) {\n  evaluation_time_ = t;\n  (void)x;\n" + outputs + logged_copies + "  return 0;\n}\n";
  files.push_back({name + ".cpp", replace_name(body, name)});
  files.push_back({name + "_main.cpp", driver_source(text, csv_header(channels), logged, settings)});
  files.push_back({"CMakeLists.txt", cmake_lists(name, w.libraries())});
  for (const std::string& h : includes) {
    if (h[0] == '<') continue;
    const std::string* shipped = shipped_file(h);
    if (!shipped) throw std::logic_error("generated code includes " + h + ", which is not shipped (cmake/embed_files.cmake)");
    files.push_back({h, *shipped});
  }
  return files;
}

}  // namespace terminus

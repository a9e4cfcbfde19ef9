#include "core/describe.hpp"

#include <algorithm>
#include <map>
#include <sstream>

namespace terminus {

namespace {

// s, padded with spaces to `width`, and a space: a column of the listing.
struct Padded {
  const std::string& s;
  size_t width;
};
Padded pad(const std::string& s, size_t width) { return {s, width}; }
std::ostream& operator<<(std::ostream& out, const Padded& p) {
  out << p.s;
  for (size_t i = p.s.size(); i < p.width; ++i) out.put(' ');
  return out.put(' ');
}

std::string shapes_of(const CompiledDiagram& c, int b, int order) {
  const DiagramBlock& e = c.diagram().block(b);
  std::string out;
  for (int p = 0; p < e.block->output_count(); ++p) {
    if (!out.empty()) out += ", ";
    if (e.block->output_count() > 1) out += e.block->output_name(p) + " ";
    out += c.shape({b, p, order}).str();
  }
  return out;
}

std::string node_name(const CompiledDiagram& c, const CompiledDiagram::Node& n) {
  const BlockInfo& info = c.diagram().block(n.block).info;
  std::string label;
  for (const auto& instance : info.scope) label += instance + "/";
  label += info.label;
  for (int k = 0; k < n.order; ++k) label = "der(" + label + ")";
  return label;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out;
}

}  // namespace

std::string describe_evaluation(const CompiledDiagram& c) {
  std::ostringstream out;
  const Diagram& d = c.diagram();
  int derivative_nodes = 0;
  for (const auto& n : c.evaluation_order()) derivative_nodes += n.order > 0;
  out << d.size() << " blocks, " << c.state_size() << " state" << (c.state_size() == 1 ? "" : "s") << ", "
      << c.evaluation_order().size() << " nodes (" << derivative_nodes << " from der), " << c.derivative_node_count()
      << " of them for dx/dt (" << c.time_only_node_count() << " on t alone), " << c.constant_nodes().size() << " constant"
      << (c.constant_nodes().size() == 1 ? "" : "s") << " folded\n";
  if (!c.discrete_rates().empty()) {
    out << "sample times:";
    for (const SampleTime& r : c.discrete_rates()) out << " " << r.str() << (&r == &c.discrete_rates().back() ? "" : ",");
    out << "\n";
  }
  if (c.zero_crossing_count() > 0) out << c.zero_crossing_count() << " zero-crossing function" << (c.zero_crossing_count() == 1 ? "" : "s") << "\n";
  if (!c.constant_nodes().empty()) {
    out << "\nconstants, computed once:\n";
    for (const auto& n : c.constant_nodes())
      out << "     " << pad(node_name(c, n), 28) << pad(d.block(n.block).type, 12) << shapes_of(c, n.block, 0) << "\n";
  }
  out << "\nevaluation order:\n";
  int i = 0;
  for (const auto& n : c.evaluation_order()) {
    std::string index = std::to_string(++i);
    const DiagramBlock& e = d.block(n.block);
    std::string where = e.info.location.known() ? e.info.location.str() : "";
    out << std::string(index.size() < 4 ? 4 - index.size() : 0, ' ') << index << " " << pad(node_name(c, n), 28)
        << pad(e.type + (n.order > 0 ? " d" + std::to_string(n.order) : ""), 12) << pad(shapes_of(c, n.block, n.order), 10)
        << pad(c.sample_time(n.block).str(), 12) << where << "\n";
  }
  bool any_state = false;
  for (int b = 0; b < d.size(); ++b) {
    const Block& blk = *d.block(b).block;
    for (int s = 0; s < blk.state_count(); ++s) {
      if (!any_state) out << "\nstates:\n";
      any_state = true;
      out << "     " << pad(d.block(b).info.label, 28) << "offset " << c.state_offset(b) << "\n";
    }
  }
  if (!d.logs().empty()) {
    out << "\nlogged:\n";
    for (const auto& l : d.logs()) out << "     " << pad(l.name, 28) << pad(c.shape(l.signal).str(), 10) << d.signal_name(l.signal) << "\n";
  }
  return out.str();
}

std::string graphviz(const CompiledDiagram& c) {
  const Diagram& d = c.diagram();
  std::ostringstream out;
  out << "digraph terminus {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\", fontsize=10];\n"
      << "  edge [fontname=\"Helvetica\", fontsize=9];\n";
  // Group blocks by subsystem instance path; nested instances become nested clusters.
  std::map<std::vector<std::string>, std::vector<int>> groups;
  for (int b = 0; b < d.size(); ++b) groups[d.block(b).info.scope].push_back(b);
  auto node = [&](int b) {
    const DiagramBlock& e = d.block(b);
    std::string style = c.is_constant(b) ? ", style=dashed" : (e.block->state_count() > 0 ? ", style=bold" : "");
    out << "  n" << b << " [label=\"" << escape(e.info.label) << "\\n" << escape(e.type) << "\"" << style << "];\n";
  };
  std::vector<std::string> open;
  int cluster = 0;
  for (const auto& [path, blocks] : groups) {
    size_t common = 0;
    while (common < open.size() && common < path.size() && open[common] == path[common]) ++common;
    while (open.size() > common) {
      out << "  }\n";
      open.pop_back();
    }
    while (open.size() < path.size()) {
      out << "  subgraph cluster_" << cluster++ << " {\n  label=\"" << escape(path[open.size()]) << "\";\n  style=rounded;\n";
      open.push_back(path[open.size()]);
    }
    for (int b : blocks) node(b);
  }
  while (!open.empty()) {
    out << "  }\n";
    open.pop_back();
  }
  for (int b = 0; b < d.size(); ++b) {
    const DiagramBlock& e = d.block(b);
    for (int u = 0; u < e.block->input_count(); ++u) {
      if (!e.inputs[u]) continue;
      const SignalRef s = *e.inputs[u];
      out << "  n" << s.block << " -> n" << b;
      std::string label;
      if (d.block(s.block).block->output_count() > 1) label = d.block(s.block).block->output_name(s.port);
      if (s.order > 0) label = "der" + (s.order > 1 ? std::to_string(s.order) : std::string()) + (label.empty() ? "" : " " + label);
      if (!label.empty()) out << " [label=\"" << escape(label) << "\"" << (s.order > 0 ? ", style=dashed" : "") << "]";
      out << ";\n";
    }
  }
  out << "}\n";
  return out.str();
}

}  // namespace terminus

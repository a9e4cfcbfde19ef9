#include "core/codegen/model_writer.hpp"

#include <algorithm>
#include <cctype>

namespace terminus {

std::string quoted(const std::string& text) {
  std::string q = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') q += '\\';
    if (ch == '\n') {
      q += "\\n";
      continue;
    }
    q += ch;
  }
  return q + "\"";
}

std::string identifier(const std::string& name) {
  std::string id;
  for (char ch : name) id += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  if (id.empty() || std::isdigit(static_cast<unsigned char>(id[0]))) id = "_" + id;
  return id;
}

// Eigen's advice: fixed sizes for small matrices (up to 16 elements or so it unrolls; a few
// hundred still live well in the object), dynamic ones, allocated once, for larger.
bool fixed_size(const Shape& s) { return s.size() <= 256; }

std::string eigen_type(const Shape& s) {
  if (!fixed_size(s)) return "Eigen::MatrixXd";
  return "Eigen::Matrix<double, " + std::to_string(s.rows) + ", " + std::to_string(s.cols) + ">";
}

namespace {
// `text` with each occurrence of the identifier `name` (not as part of a longer one) replaced.
std::string replace_identifier(const std::string& text, const std::string& name, const std::string& by) {
  auto part_of_identifier = [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; };
  std::string out;
  size_t from = 0;
  for (size_t at = text.find(name); at != std::string::npos; at = text.find(name, at + 1)) {
    const bool starts = at == 0 || !part_of_identifier(text[at - 1]);
    const bool ends = at + name.size() == text.size() || !part_of_identifier(text[at + name.size()]);
    if (!starts || !ends) continue;
    out += text.substr(from, at - from) + by;
    from = at + name.size();
  }
  return out + text.substr(from);
}

// The lines of `code`, each indented by `by` spaces.
std::string indented(const std::string& code, int by) {
  std::string out, pad(static_cast<size_t>(by), ' ');
  size_t start = 0;
  while (start < code.size()) {
    size_t end = code.find('\n', start);
    if (end == std::string::npos) end = code.size();
    if (end > start) out += pad + code.substr(start, end - start);
    out += '\n';
    start = end + 1;
  }
  return out;
}
// Above this many elements a buffer is allocated (once, with the model) rather than held in it.
constexpr Index largest_held_buffer = 1 << 14;
}  // namespace

// What one block sees while it writes its code.
class ModelWriter::BlockEmitter final : public Emitter {
 public:
  BlockEmitter(ModelWriter& w, int block) : w_(w), block_(block), c_(w.diagram_.context(block)) {}
  const std::string& code() const { return code_; }

  std::string in(InputPort u, int order) override {
    const auto& source = w_.diagram_.diagram().block(block_).inputs.at(static_cast<size_t>(u.index));
    if (order > 0 && c_.din_is_zero(u, order)) {
      w_.zeros_ = std::max(w_.zeros_, c_.input_shape(u).size());
      return "zeros";
    }
    SignalRef s = *source;
    s.order += order;
    return w_.buffer(s);
  }
  std::string out(OutputPort y, int order) override { return w_.buffer({block_, y.index, order}); }
  std::string state(StatePort s) override { return "(x + " + std::to_string(c_.state_offset(s)) + ")"; }
  std::string dstate(StatePort s) override { return "(xdot + " + std::to_string(c_.state_offset(s)) + ")"; }
  std::string initial_state(StatePort s) override {
    for (const InitialValue& v : w_.initial_values_)
      if (v.block == block_ && v.state == s.index) return "p." + v.member + ".data()";
    const DiagramBlock& b = w_.diagram_.diagram().block(block_);
    std::string name = identifier(w_.diagram_.diagram().user_name(block_) + (b.block->state_count() > 1 ? "_" + b.block->state_name(s.index) : ""));
    auto taken = [&](const std::string& n) {
      return std::any_of(w_.initial_values_.begin(), w_.initial_values_.end(), [&](const InitialValue& v) { return v.member == n; });
    };
    for (int k = 2; taken(name); ++k) name += "_" + std::to_string(k);
    w_.initial_values_.push_back({name, c_.state_shape(s), block_, s.index});
    return "p." + name + ".data()";
  }
  Shape input_shape(InputPort u) const override { return c_.input_shape(u); }
  Shape output_shape(OutputPort y) const override { return c_.output_shape(y); }
  Shape state_shape(StatePort s) const override { return c_.state_shape(s); }
  bool din_is_zero(InputPort u, int order) const override { return c_.din_is_zero(u, order); }
  std::string time() const override { return "t"; }

  void line(const std::string& code) override { code_ += code + "\n"; }
  std::string member(const std::string& type, const std::string& stem, const std::string& construct) override {
    const auto key = std::make_pair(block_, stem);
    if (auto it = w_.member_names_.find(key); it != w_.member_names_.end()) return it->second;
    const std::string name = "b" + std::to_string(block_) + "_" + identifier(stem);
    w_.member_names_[key] = name;
    w_.members_.push_back({type, name, construct});
    return name;
  }
  void fault_if(const std::string& condition, const std::string& message) override {
    line("if (" + condition + ") return fault(" + quoted(w_.describe(block_)) + ", " + quoted(message) + ");");
  }
  void include(const std::string& header) override { w_.includes_.insert(header); }
  void link(const std::string& package, const std::string& libraries, const std::string& include_dirs) override {
    for (const Library& l : w_.libraries_)
      if (l.package == package) return;
    w_.libraries_.push_back({package, libraries, include_dirs});
  }

 private:
  ModelWriter& w_;
  int block_;
  const Context& c_;
  std::string code_;
};

ModelWriter::ModelWriter(CompiledDiagram& diagram) : diagram_(diagram) {}

void ModelWriter::problem(int block, const std::string& message) {
  if (!reported_.insert(block).second) return;  // one per block
  problems_.push_back({diagram_.diagram().block(block).info.location, describe(block) + " " + message});
}

// An integrator's output is its state (as the engine lends it, core/shared_buffers.cpp).
bool ModelWriter::lent(SignalRef s, Index* offset) const {
  Block::Integration ports;
  if (s.order != 0 || !diagram_.diagram().block(s.block).block->integrates(ports) || ports.output.index != s.port) return false;
  if (offset) *offset = diagram_.context(s.block).state_offset(ports.state);
  return true;
}

std::string ModelWriter::expression(const Buffer& b) { return b.size > largest_held_buffer ? b.name + ".get()" : b.name; }

std::string ModelWriter::buffer(SignalRef s) {
  if (auto same = same_as_.find({s.block, s.port, s.order}); same != same_as_.end()) {
    const auto [block, port, order] = same->second;
    s = {block, port, order};
  }
  if (Index offset = 0; lent(s, &offset)) return "(x + " + std::to_string(offset) + ")";
  const Shape shape = diagram_.shape(s);
  if (shape.sparse) problem(s.block, "has a sparse output, which generated code does not hold");
  const auto key = std::make_tuple(s.block, s.port, s.order);
  if (diagram_.is_constant(s.block)) {
    if (s.order > 0) {
      zeros_ = std::max(zeros_, shape.size());
      return "zeros";
    }
    auto [it, added] = constants_.try_emplace(key, "c" + std::to_string(s.block) + "_" + std::to_string(s.port));
    return it->second;
  }
  auto it = buffers_.find(key);
  if (it == buffers_.end()) {
    const std::string name = "s" + std::to_string(s.block) + "_" + std::to_string(s.port) + (s.order ? "_d" + std::to_string(s.order) : "");
    it = buffers_.emplace(key, Buffer{name, shape.size()}).first;
  }
  if (section_ != Section::derivatives) it->second.local = false;
  return expression(it->second);
}

std::string ModelWriter::emit(int block, const Emission& what) {
  BlockEmitter e(*this, block);
  if (!diagram_.diagram().block(block).block->emit(e, what)) {
    problem(block, "has no generated code (`terminus blocks " + diagram_.diagram().block(block).type + "`)");
    return "";
  }
  return e.code();
}

std::string ModelWriter::node(const CompiledDiagram::Node& n) {
  Block::Integration ports;
  if (n.order == 0 && diagram_.diagram().block(n.block).block->integrates(ports)) return "";  // y is x
  const std::string code = emit(n.block, {Emission::Kind::output, n.order});
  const std::string what = "  // " + std::string(n.order == 0 ? "" : "d" + std::to_string(n.order) + " of ") + describe(n.block);
  // The code with its own outputs' names as placeholders: the same for the same computation.
  std::string signature = code;
  std::vector<std::tuple<int, int, int>> outputs;
  for (int p = 0; p < diagram_.diagram().block(n.block).block->output_count(); ++p) {
    const auto key = std::make_tuple(n.block, p, n.order);
    outputs.push_back(key);
    if (auto it = buffers_.find(key); it != buffers_.end()) signature = replace_identifier(signature, it->second.name, "@" + std::to_string(p) + "@");
  }
  auto [earlier, first] = written_.try_emplace(signature, outputs);
  if (first || code.empty()) return what + "\n  {\n" + indented(code, 4) + "  }\n";
  for (size_t p = 0; p < outputs.size(); ++p) {
    buffers_.erase(outputs[p]);
    same_as_[outputs[p]] = earlier->second[p];
    if (section_ != Section::derivatives)
      if (auto it = buffers_.find(earlier->second[p]); it != buffers_.end()) it->second.local = false;
  }
  return what + ": the same as " + describe(std::get<0>(earlier->second[0])) + "'s\n";
}

std::string ModelWriter::state_derivative(int block) {
  const std::string code = emit(block, {Emission::Kind::state_derivative, 0});
  return "  // dx/dt of " + describe(block) + "\n  {\n" + indented(code, 4) + "  }\n";
}

std::string ModelWriter::initial_state(int block) { return indented(emit(block, {Emission::Kind::initial_state, 0}), 2); }

std::string ModelWriter::local_declarations() const {
  std::string text;
  for (const auto& [key, b] : buffers_)
    if (!held_by_model(b)) text += "  alignas(16) double " + b.name + "[" + std::to_string(std::max<Index>(b.size, 1)) + "];\n";
  return text;
}

std::string ModelWriter::buffer_declarations() const {
  std::string text;
  for (const auto& [key, b] : buffers_) {
    if (!held_by_model(b)) continue;
    const auto [block, port, order] = key;
    const std::string what = "  // " + std::string(order ? "d" + std::to_string(order) + " of " : "") +
                             diagram_.diagram().signal_name({block, port, 0}) + "\n";
    if (b.size > largest_held_buffer) {
      text += what + "  std::unique_ptr<double[]> " + b.name + " = std::make_unique<double[]>(" + std::to_string(b.size) + ");\n";
    } else {
      text += what + "  alignas(16) double " + b.name + "[" + std::to_string(std::max<Index>(b.size, 1)) + "] = {};\n";
    }
  }
  return text;
}

std::string ModelWriter::member_declarations() const {
  std::string text;
  for (const Member& m : members_) {
    std::string init;
    if (m.construct.empty()) init = "{}";
    else if (m.construct[0] == '=') init = " " + m.construct;
    else init = " = " + m.type + m.construct;
    text += "  " + m.type + " " + m.name + init + ";\n";
  }
  return text;
}

std::string ModelWriter::constant_definitions() const {
  std::string text;
  for (const auto& [key, name] : constants_) {
    const auto [block, port, order] = key;
    text += "// " + diagram_.diagram().signal_name({block, port, 0}) + "\n";
    text += "constexpr double " + name + "[] = " + literal_list(diagram_.signal({block, port, 0}).value()) + ";\n";
  }
  if (zeros_ > 0) text += "constexpr double zeros[" + std::to_string(zeros_) + "] = {};\n";
  return text;
}

}  // namespace terminus

// The compiler: connections, shape inference, der() expansion into derivative nodes,
// constant detection, evaluation order with algebraic-loop detection, buffer wiring.
#include "core/compiled_diagram.hpp"
#include "core/algebraic_solve.hpp"
#include "core/limits.hpp"
#include "core/loop_cut.hpp"
#include "core/context_wiring.hpp"
#include "core/held_derivative.hpp"
#include "core/sample_times.hpp"
#include "core/signal_jacobian.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>
#include <new>
#include <optional>
#include <tuple>

namespace terminus {

namespace {

// Highest derivative order the compiler will expand; deeper requests mean a signal
// depends on its own derivative.
constexpr int max_derivative_order = 16;

struct Pending {};  // a shape rule asked for a shape not yet known

}  // namespace

class Compiler {
 public:
  Compiler(Diagram d, DiagramRates rates, const CompileOptions& options) : result_(new CompiledDiagram), options_(options) {
    result_->diagram_ = std::move(d);
    result_->rates_ = std::move(rates);
    result_->options_ = options;
  }

  std::unique_ptr<CompiledDiagram> run() {
    check_connections();
    flush();
    // Loops first: a loop of blocks also leaves their shapes undetermined, and the loop is the real error.
    analyse_constants();
    schedule();
    flush();
    infer_shapes();
    flush();
    note_cuts();
    allocate_and_wire();
    attach_jacobians();
    prepare_blocks();
    evaluate_constants();
    result_->share_buffers();
    return std::move(result_);
  }

 private:
  Diagram& d() { return result_->diagram_; }
  const DiagramBlock& entry(int b) { return d().block(b); }
  Block& block(int b) { return *d().block(b).block; }

  std::string describe(int b) {
    const DiagramBlock& e = entry(b);
    return e.type + " '" + e.info.label + "'";
  }

  void error(const SourceLocation& at, std::string message, std::vector<std::string> notes = {}) {
    diagnostics_.push_back({at, std::move(message), std::move(notes)});
    diagnostic_blocks_.push_back(-1);
  }
  // An error of block b: dropped at flush() if it is a consequence of an error upstream.
  void block_error(int b, std::string message, std::vector<std::string> notes = {}) {
    error(entry(b).info.location, std::move(message), std::move(notes));
    diagnostic_blocks_.back() = b;
  }
  // The independent errors, in the order of the files: an error of a block that a block with
  // an error of its own feeds (the sum after a failed product) is that error's consequence.
  void flush() {
    if (diagnostics_.empty()) return;
    std::vector<int> reached_from(d().size(), -1);  // the failed block whose consumers reached it
    std::vector<std::vector<int>> consumers(d().size());
    for (int c = 0; c < d().size(); ++c)
      for (const auto& input : entry(c).inputs)
        if (input) consumers[input->block].push_back(c);
    std::vector<std::pair<int, int>> frontier;  // (block, the failed block it was reached from)
    for (int b : diagnostic_blocks_)
      if (b >= 0) frontier.push_back({b, b});
    while (!frontier.empty()) {
      auto [b, from] = frontier.back();
      frontier.pop_back();
      for (int c : consumers[b])
        if (reached_from[c] < 0 && c != from) {
          reached_from[c] = from;
          frontier.push_back({c, from});
        }
    }
    std::vector<size_t> kept;
    for (size_t i = 0; i < diagnostics_.size(); ++i)
      if (diagnostic_blocks_[i] < 0 || reached_from[diagnostic_blocks_[i]] < 0) kept.push_back(i);
    if (kept.empty()) kept.push_back(0);  // errors in a cycle each reach the others: the first stands for them
    // Files in the order their first error appears, then line and column.
    std::vector<const SourceFile*> files;
    std::vector<size_t> file_rank(diagnostics_.size());
    for (size_t i : kept) {
      const SourceFile* f = diagnostics_[i].location.file.get();
      file_rank[i] = static_cast<size_t>(std::find(files.begin(), files.end(), f) - files.begin());
      if (file_rank[i] == files.size()) files.push_back(f);
    }
    auto position = [&](size_t i) {
      return std::tuple(file_rank[i], diagnostics_[i].location.line, diagnostics_[i].location.column);
    };
    std::stable_sort(kept.begin(), kept.end(), [&](size_t a, size_t b) { return position(a) < position(b); });
    std::vector<Diagnostic> independent;
    for (size_t i : kept) independent.push_back(std::move(diagnostics_[i]));
    diagnostics_.clear();
    diagnostic_blocks_.clear();
    throw DiagramError(std::move(independent));
  }

  // ---- connections -------------------------------------------------------
  void check_connections() {
    for (int b = 0; b < d().size(); ++b) {
      const DiagramBlock& e = entry(b);
      for (int u = 0; u < e.block->input_count(); ++u) {
        if (!e.inputs[u])
          error(e.info.location, "input '" + e.block->input_name(u) + "' of " + describe(b) + " is not connected");
        else if (e.inputs[u]->order > max_derivative_order)
          error(e.input_locations[u], "derivative of order " + std::to_string(e.inputs[u]->order) +
                                          " exceeds the limit of " + std::to_string(max_derivative_order));
      }
    }
    for (const auto& l : d().logs())
      if (l.signal.block < 0 || l.signal.block >= d().size())
        error(l.location, "logged signal '" + l.name + "' does not exist");
  }

  // ---- shapes ------------------------------------------------------------
  class Query : public ShapeQuery {
   public:
    Query(Compiler& c, int b, bool stalled = false) : c_(c), b_(b), stalled_(stalled) {}
    Shape operator[](InputPort u) const override {
      if (u.index < 0 || u.index >= input_count()) throw std::logic_error("shape rule asked for a port that does not exist");
      SignalRef s = *c_.entry(b_).inputs[u.index];
      const auto& shape = c_.output_shapes_[s.block][s.port];
      if (!shape) throw Pending{};
      return *shape;
    }
    int input_count() const override { return c_.block(b_).input_count(); }
    bool stalled() const override { return stalled_; }
    bool known(InputPort u) const override {
      const SignalRef s = *c_.entry(b_).inputs.at(static_cast<size_t>(u.index));
      return c_.output_shapes_[s.block][s.port].has_value();
    }
    Shape output(OutputPort y) const override {
      const auto& shape = c_.output_shapes_[b_].at(y.index);
      if (!shape) throw Pending{};
      return *shape;
    }
    const Block& source(InputPort u, int* order) const override {
      if (u.index < 0 || u.index >= input_count()) throw std::logic_error("a block asked for the source of a port that does not exist");
      SignalRef s = *c_.entry(b_).inputs[u.index];
      if (order) *order = s.order;
      return c_.block(s.block);
    }

   private:
    Compiler& c_;
    int b_;
    bool stalled_;
  };

  std::string shape_error_text(int b, const ShapeError& e) {
    std::string text = describe(b) + ": " + e.what();
    std::string parts;
    for (InputPort u : e.ports()) {
      SignalRef s = *entry(b).inputs[u.index];
      const auto& shape = output_shapes_[s.block][s.port];
      parts += (parts.empty() ? "" : ", ") + d().signal_name(s) + " is " + (shape ? shape->str() : "unknown");
    }
    return parts.empty() ? text : text + ": " + parts;
  }

  // A shape over the documented limits is refused before any buffer is allocated.
  static void check_limits(const Shape& s) {
    const double elements = static_cast<double>(s.rows) * static_cast<double>(s.cols);
    char text[200];
    if (s.sparse && (s.rows > limits::sparse_dimension || s.cols > limits::sparse_dimension)) {
      std::snprintf(text, sizeof text, "the result would be %s, over the limit of %ld rows and columns", s.str().c_str(),
                    limits::sparse_dimension);
      throw ShapeError(text);
    }
    if (!s.sparse && elements > limits::signal_elements) {
      std::snprintf(text, sizeof text, "the result would be %s (%.3g elements, %.3g GB), over the limit of %.0f elements",
                    s.str().c_str(), elements, 8 * elements / 1e9, limits::signal_elements);
      throw ShapeError(text);
    }
  }

  // tentative: the shapes that can be inferred now, with no error reported and no block's
  // own check run (to choose where to cut a loop).
  void infer_shapes(bool tentative = false) {
    const int n = d().size();
    output_shapes_.assign(n, {});
    state_shapes_.assign(n, {});
    std::vector<char> failed(n, 0);
    for (int b = 0; b < n; ++b) {
      output_shapes_[b].resize(block(b).output_count());
      state_shapes_[b].resize(block(b).state_count());
    }
    auto try_rule = [&](int b, const ShapeRule& rule, std::optional<Shape>& slot, bool stalled = false) -> bool {
      if (slot || failed[b]) return false;
      try {
        Shape s = rule(Query(*this, b, stalled));
        if (s.rows < 0 || s.cols < 0) throw ShapeError("negative dimension");
        check_limits(s);
        slot = s;
        return true;
      } catch (const Pending&) {
        return false;
      } catch (const ShapeError& e) {
        failed[b] = 1;
        block_error(b, shape_error_text(b, e));
        return false;
      }
    };
    // A rule is a function of the shapes it reads: one that suspended is tried again only once
    // a shape it may read (its inputs', its block's own) is new, and in a stalled pass only if
    // it has not suspended in one since. Each stalled pass makes one fallback, so without this
    // a diagram of k such loops would try every block k times (2000 loops: 26 s).
    std::vector<std::vector<int>> consumers(n);
    for (int c = 0; c < n; ++c)
      for (const auto& input : entry(c).inputs)
        if (input) consumers[input->block].push_back(c);
    std::vector<char> dirty(n, 1), stalled_tried(n, 0);
    auto touched = [&](int b) {
      dirty[b] = 1;
      stalled_tried[b] = 0;
      for (int c : consumers[b]) dirty[c] = 1, stalled_tried[c] = 0;
    };
    auto propagate = [&](bool stalled) {
      bool progress = false;
      for (int b = 0; b < n; ++b) {
        if (failed[b] || (stalled ? stalled_tried[b] : !dirty[b])) continue;
        dirty[b] = 0;
        if (stalled) stalled_tried[b] = 1;
        bool block_progress = false;
        for (int p = 0; p < block(b).output_count(); ++p)
          block_progress |= try_rule(b, block(b).output_shape_rule(p), output_shapes_[b][p], stalled);
        for (int s = 0; s < block(b).state_count(); ++s)
          block_progress |= try_rule(b, block(b).state_shape_rule(s), state_shapes_[b][s], stalled);
        if (block_progress) touched(b);
        progress |= block_progress;
        if (stalled && block_progress) return true;  // one fallback at a time, then propagate again
      }
      return progress;
    };
    while (propagate(false) || propagate(true)) {
    }
    if (tentative) return;
    for (int b = 0; b < n; ++b) {
      if (failed[b]) continue;
      bool known = true;
      for (const auto& s : output_shapes_[b]) known = known && s.has_value();
      for (const auto& s : state_shapes_[b]) known = known && s.has_value();
      if (!known) {
        block_error(b, "cannot infer the shape of " + describe(b),
              {"its shape depends on itself through a feedback loop; give the loop's integrator an explicit initial value"});
        continue;
      }
      try {
        block(b).check_shapes(Query(*this, b));
        block(b).bind_sources(Query(*this, b));
      } catch (const ShapeError& e) {
        block_error(b, shape_error_text(b, e));
      } catch (const Pending&) {
        // an input's shape is unknown: already reported at its source
      }
    }
  }

  // ---- which derivatives vanish, which blocks are constant --------------
  bool time_varying_source(int b) {
    return block(b).state_count() > 0 || block(b).depends_on_time() || block(b).is_algebraic_constraint() || discrete(b);
  }
  // Of a discrete rate: computed at its sample hits and held between them.
  bool discrete(int b) const { return rate_index(b) >= 0; }
  // The loops' cuts, added after the rate pass, are continuous (algebraic unknowns).
  int rate_index(int b) const {
    const auto& index = result_->rates_.index;
    return b < static_cast<int>(index.size()) ? index[b] : -1;
  }
  // A block whose inputs are read after every output is computed: dx/dt, or a constraint's g.
  bool closes_evaluation(int b) { return block(b).state_count() > 0 || block(b).is_algebraic_constraint(); }

  // Inputs' derivative orders that node (b, k) reads: [0, k] with feedthrough, [0, k-1] without;
  // only values where the block holds its derivatives at 0.
  int input_order_limit(int b, int u, int k) {
    if (block(b).holds_derivatives()) return 0;
    return block(b).feedthrough(u) == Feedthrough::direct ? k : k - 1;
  }

  // The k-th derivative (k >= 1) of block b's outputs is identically zero.
  bool is_zero(int b, int k) {
    if (k == 0) return false;
    if (discrete(b)) return true;  // held between hits (a der() of it into a continuous block was refused)
    // Memoised for orders up to max + 1, the highest an input is ever read at; a higher order
    // (only met on the way to reporting the overflow) reads only those.
    signed char* memo = k < node_orders ? &zero_[node(b, k)] : nullptr;
    if (memo && *memo >= 0) return *memo;
    if (memo) *memo = 0;  // in progress: a cycle through here is not provably zero
    bool zero = !time_varying_source(b);
    for (int u = 0; zero && u < block(b).input_count(); ++u) {
      SignalRef s = *entry(b).inputs[u];
      for (int j = 1; zero && j <= input_order_limit(b, u, k); ++j)
        if (s.order + j <= max_derivative_order + 1) zero = is_zero(s.block, s.order + j);
    }
    if (memo) *memo = zero;
    return zero;
  }
  bool is_zero(SignalRef s) { return is_zero(s.block, s.order); }

  void analyse_constants() {
    const int n = d().size();
    constant_.assign(n, -1);
    zero_.assign(static_cast<size_t>(n) * node_orders, -1);
    for (int b = 0; b < n; ++b) is_constant(b);
  }
  bool is_constant(int b) {
    if (constant_[b] >= 0) return constant_[b];
    constant_[b] = 0;  // in progress
    bool c = !time_varying_source(b);
    for (int u = 0; c && u < block(b).input_count(); ++u) {
      SignalRef s = *entry(b).inputs[u];
      c = s.order == 0 ? is_constant(s.block) : is_zero(s);
    }
    constant_[b] = c;
    return c;
  }

  // ---- evaluation order --------------------------------------------------
  enum class Mark : char { unvisited, active, done };

  // The evaluation order. Where loops are solved, the depth-first search records each loop it
  // closes (a back edge) and goes on; they are all cut, and the order sought again: removing
  // every back edge of a depth-first search leaves no cycle, so one pass usually suffices (a
  // loop cut elsewhere than at its back edge may leave another, found by the next).
  void schedule() {
    for (const int blocks = d().size();;) {
      schedule_once();
      if (loops_to_cut_.empty()) return;
      cut_loops();
      analyse_constants();
      cutting_ = static_cast<int>(cuts_.size()) < blocks;  // bounded: past it, a loop is an error
    }
  }

  void schedule_once() {
    result_->order_.clear();
    result_->constants_.clear();
    stack_.clear();
    loop_found_ = false;
    marks_.assign(static_cast<size_t>(d().size()) * node_orders, Mark::unvisited);
    highest_order_.assign(d().size(), 0);
    for (int b = 0; b < d().size(); ++b) visit(b, 0);
    for (int b = 0; b < d().size(); ++b)
      if (closes_evaluation(b))
        for (int u = 0; u < block(b).input_count(); ++u) visit(*entry(b).inputs[u]);
    for (const auto& l : d().logs()) visit(l.signal.block, l.signal.order);
  }
  void visit(SignalRef s) { visit(s.block, s.order); }

  void visit(int b, int k) {
    if (loop_found_ || is_zero(b, k)) return;
    if (k > max_derivative_order) return report_order_overflow(b);
    Mark& mark = marks_[node(b, k)];
    if (mark == Mark::done) return;
    if (mark == Mark::active) return report_loop(b, k);
    if (k > 0 && k > block(b).derivative_order()) {
      error(entry(b).info.location, "der() needs the derivative" + (k > 1 ? " of order " + std::to_string(k) : std::string()) +
                                        " of " + describe(b) + ", which has no derivative rule" +
                                        (block(b).derivative_order() > 0 ? " of that order" : ""));
      mark = Mark::done;
      return;
    }
    mark = Mark::active;
    stack_.push_back({b, k});
    for_each_dependency(b, k, [this](int db, int dk) { visit(db, dk); });
    stack_.pop_back();
    marks_[node(b, k)] = Mark::done;  // (the table is not resized while visiting)
    if (loop_found_) return;
    highest_order_[b] = std::max(highest_order_[b], k);
    (k == 0 && constant_[b] ? result_->constants_ : result_->order_).push_back({b, k});
  }

  void report_loop(int b, int k) {
    loop_found_ = true;
    auto start = std::find_if(stack_.begin(), stack_.end(), [&](const CompiledDiagram::Node& n) { return n.block == b && n.order == k; });
    // A loop of values (no der() in it) is cut, where the options allow it and a cut is possible.
    const bool of_values = std::all_of(start, stack_.end(), [](const CompiledDiagram::Node& n) { return n.order == 0; });
    if (options_.solve_algebraic_loops && of_values && cutting_) {
      loop_found_ = false;  // the search goes on past this back edge
      loops_to_cut_.emplace_back(start, stack_.end());
      return;
    }
    std::vector<std::string> notes;
    for (auto it = start; it != stack_.end(); ++it) {
      const DiagramBlock& e = entry(it->block);
      std::string what = it->order == 0 ? describe(it->block) : "der" + std::string(it->order > 1 ? "^" + std::to_string(it->order) : "") + " of " + describe(it->block);
      notes.push_back(what + (e.info.location.known() ? " at " + e.info.location.str() : std::string()));
    }
    notes.push_back("which needs " + describe(b) + " again");
    notes.push_back("every signal in the loop depends on itself at the same instant; break the loop with an integrator, "
                    "or write the implicit equation as solve(M, B) (M \\ B) or algebraic(g)");
    if (!options_.solve_algebraic_loops && of_values)
      notes.push_back("algebraic_loops = error keeps loops out; without it the loop is solved as an algebraic constraint");
    const auto members = std::distance(start, stack_.end());
    error(entry(b).info.location, "algebraic loop through " + std::to_string(members) + " block" + (members == 1 ? "" : "s"), notes);
  }

  // Cuts each loop found (loop[i] reads loop[i + 1], the last reads the first) at its signal
  // with the fewest elements, among those whose shapes can be inferred now: its consumer reads
  // it through a LoopCut, whose z the engine solves for with z = u. A loop that an earlier cut
  // of the same pass already broke is left.
  void cut_loops() {
    std::vector<std::vector<CompiledDiagram::Node>> loops;
    loops.swap(loops_to_cut_);
    const size_t mark = diagnostics_.size();
    infer_shapes(true);
    diagnostics_.resize(mark);
    diagnostic_blocks_.resize(mark);
    std::vector<std::pair<int, int>> cut_edges;  // (consumer, producer) cut in this pass
    for (const auto& loop : loops) {
      bool broken = false;
      for (size_t i = 0; i < loop.size() && !broken; ++i)
        broken = std::find(cut_edges.begin(), cut_edges.end(), std::pair(loop[i].block, loop[(i + 1) % loop.size()].block)) != cut_edges.end();
      if (!broken) cut_edges.push_back(cut_loop(loop));
    }
  }

  std::pair<int, int> cut_loop(const std::vector<CompiledDiagram::Node>& loop) {
    int best_consumer = -1;
    SignalRef best;
    double best_size = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < loop.size(); ++i) {
      const int consumer = loop[i].block, producer = loop[(i + 1) % loop.size()].block;
      for (const auto& input : entry(consumer).inputs) {
        if (!input || input->block != producer || input->order != 0) continue;
        const auto& shape = output_shapes_[producer][input->port];
        const double size = shape ? static_cast<double>(shape->size()) : std::numeric_limits<double>::max();
        if (best_consumer < 0 || size < best_size) {
          best_consumer = consumer;
          best = *input;
          best_size = size;
        }
        break;
      }
    }
    if (best_consumer < 0) throw std::logic_error("an algebraic loop without an edge between its blocks");
    std::string members;
    for (size_t i = 0; i < loop.size(); ++i) {
      const DiagramBlock& e = entry(loop[i].block);
      members += (i ? ", " : "") + describe(loop[i].block) + (e.info.location.known() ? " at " + e.info.location.file_line() : std::string());
    }
    BlockInfo info = entry(best.block).info;
    info.label = d().signal_name(best);
    const int cut = d().add(std::make_unique<LoopCut>(), "loop_cut", "", info);
    d().connect(best, {cut, 0}, info.location);
    for (auto& input : d().block(best_consumer).inputs)
      if (input && *input == best) input = SignalRef{cut, 0, 0};
    cuts_.push_back({cut, static_cast<int>(loop.size()), members});
    return {best_consumer, best.block};
  }

  // A note per cut loop, once its shape is known.
  void note_cuts() {
    for (const Cut& c : cuts_) {
      const DiagramBlock& e = entry(c.block);
      result_->notes_.push_back({e.info.location,
                                 "algebraic loop through " + std::to_string(c.blocks) + " block" + (c.blocks == 1 ? "" : "s") +
                                     ", solved as an algebraic constraint on " + e.info.label + " (" +
                                     output_shapes_[c.block][0]->str() + ")",
                                 {"the loop: " + c.members,
                                  "each evaluation solves for " + e.info.label + " by Newton's iteration; "
                                  "simulate algebraic_loops = error rejects the loop instead"},
                                 "note"});
    }
  }

  void report_order_overflow(int b) {
    loop_found_ = true;
    error(entry(b).info.location, "derivative order exceeds " + std::to_string(max_derivative_order) + " at " + describe(b),
          {"a signal depends on its own time derivative: that is an algebraic loop through der()"});
  }

  // ---- buffers and wiring --------------------------------------------------
  Signal* new_signal(const Shape& s) {
    result_->storage_.push_back(std::make_unique<Signal>());
    result_->storage_.back()->allocate(s);
    return result_->storage_.back().get();
  }

  // The buffer of signal (b, p, k): a computed one, or a zero-filled one for a vanishing derivative.
  double buffer_bytes_ = 0;  // the dense buffers allocated so far
  Signal* signal_for(int b, int p, int k) {
    auto& slots = result_->signals_[b][p];
    if (static_cast<int>(slots.size()) <= k) slots.resize(k + 1, nullptr);
    if (slots[k]) return slots[k];
    const Shape& shape = *output_shapes_[b][p];
    try {
      slots[k] = new_signal(shape);
    } catch (const std::bad_alloc&) {  // each buffer is within the limits, but not all of them fit
      char text[240];
      std::snprintf(text, sizeof text, "out of memory for a %s buffer of %s (%.3g MB) after %.3g GB of the diagram's buffers",
                    shape.str().c_str(), describe(b).c_str(), 8e-6 * static_cast<double>(shape.size()), 1e-9 * buffer_bytes_);
      throw DiagramError(entry(b).info.location, text);
    }
    if (!shape.sparse) buffer_bytes_ += 8.0 * static_cast<double>(shape.size());
    return slots[k];
  }

  void allocate_and_wire() {
    CompiledDiagram& r = *result_;
    const int n = d().size();
    r.signals_.resize(n);
    r.contexts_.resize(n);
    r.state_offset_.assign(n, 0);
    r.constant_block_.assign(constant_.begin(), constant_.end());
    for (int b = 0; b < n; ++b) r.signals_[b].resize(block(b).output_count());
    for (int b = 0; b < n; ++b) {
      ContextWiring w(r.contexts_[b]);
      w.point(&r.point_);
      w.options(&r.options_);
      int top = highest_order_[b];
      w.outputs(block(b).output_count());
      for (int p = 0; p < block(b).output_count(); ++p)
        for (int k = 0; k <= top; ++k) w.output(p, k, signal_for(b, p, k));
      w.inputs(block(b).input_count());
      for (int u = 0; u < block(b).input_count(); ++u) {
        SignalRef s = *entry(b).inputs[u];
        for (int j = 0; j <= std::max(0, input_order_limit(b, u, top)); ++j)
          w.input(u, j, signal_for(s.block, s.port, s.order + j), is_zero(s.block, s.order + j));
      }
      r.state_offset_[b] = r.state_size_;
      for (int s = 0; s < block(b).state_count(); ++s) {
        w.state(r.state_size_, *state_shapes_[b][s]);
        r.state_size_ += state_shapes_[b][s]->size();
      }
      if (block(b).state_count() > 0) r.stateful_blocks_.push_back(b);
      if (block(b).is_algebraic_constraint()) r.algebraic_blocks_.push_back(b);
      if (block(b).observes_major_steps()) r.observers_.push_back(b);
      if (block(b).observes_major_steps() && block(b).state_count() > 0) r.may_reset_states_ = true;
    }
    for (const auto& l : d().logs()) signal_for(l.signal.block, l.signal.port, l.signal.order);
    classify_nodes();
  }

  // Nodes (b, j) that node (b, k) reads: its inputs' orders and its own lower orders.
  template <class F>
  void for_each_dependency(int b, int k, F&& f) {
    for (int u = 0; u < block(b).input_count(); ++u) {
      SignalRef s = *entry(b).inputs[u];
      for (int j = 0; j <= input_order_limit(b, u, k); ++j)
        if (!is_zero(s.block, s.order + j)) f(s.block, s.order + j);
    }
    for (int j = 0; j < k; ++j) f(b, j);
  }

  // Splits the evaluation order into the nodes dx/dt needs and the rest, and marks the
  // nodes that depend on t alone (their values can be reused at a repeated t).
  void classify_nodes() {
    CompiledDiagram& r = *result_;
    std::vector<int> index(static_cast<size_t>(d().size()) * node_orders, -1);  // node -> its place in the order
    for (size_t i = 0; i < r.order_.size(); ++i) index[node(r.order_[i].block, r.order_[i].order)] = static_cast<int>(i);
    auto place = [&](int b, int k) { return k < node_orders ? index[node(b, k)] : -1; };
    const size_t n = r.order_.size();
    std::vector<char> time_only(n, 1), needed(n, 0);
    for (size_t i = 0; i < n; ++i) {  // the order is topological: dependencies come first
      const auto [b, k] = r.order_[i];
      if (closes_evaluation(b) || block(b).observes_major_steps()) time_only[i] = 0;
      for_each_dependency(b, k, [&](int db, int dk) {
        if (const int at = place(db, dk); at >= 0 && !time_only[at]) time_only[i] = 0;
      });
    }
    std::vector<int> stack;
    auto need = [&](int b, int k) {
      if (const int at = place(b, k); at >= 0 && !needed[at]) {
        needed[at] = 1;
        stack.push_back(at);
      }
    };
    // state_derivative() reads the inputs and the block's own outputs; so does a constraint's solve.
    for (int b = 0; b < d().size(); ++b) {
      if (!closes_evaluation(b)) continue;
      need(b, 0);
      for (int u = 0; u < block(b).input_count(); ++u) need(entry(b).inputs[u]->block, entry(b).inputs[u]->order);
    }
    while (!stack.empty()) {
      const auto [b, k] = r.order_[stack.back()];
      stack.pop_back();
      for_each_dependency(b, k, need);
    }
    for (size_t i = 0; i < n; ++i) {
      const auto [b, k] = r.order_[i];
      CompiledDiagram::Step step{&block(b), &r.contexts_[b], k, b, static_cast<bool>(time_only[i]), rate_index(b)};
      if (k == 0 && rate_index(b) >= 0) r.updaters_.push_back(b);
      r.steps_.push_back(step);
      if (!needed[i]) r.output_steps_.push_back(step);
    }
    // dx/dt's nodes on t alone first: they read nothing else (besides constants), so the order
    // stays topological, and a repeated t skips a prefix of it.
    for (int pass = 0; pass < 2; ++pass)
      for (size_t i = 0; i < n; ++i)
        if (needed[i] && static_cast<bool>(time_only[i]) == (pass == 0)) r.derivative_steps_.push_back(r.steps_[i]);
    for (const auto& s : r.derivative_steps_) r.time_only_steps_ += s.time_only;
  }

  void prepare_blocks() {
    CompiledDiagram& r = *result_;
    std::vector<char> prepared(d().size(), 0);
    auto prepare = [&](int b) {
      if (prepared[b]) return;
      prepared[b] = 1;
      try {
        block(b).prepare(r.contexts_[b]);
      } catch (const std::exception& e) {
        error(entry(b).info.location, describe(b) + ": " + e.what());
      }
    };
    for (const auto& node : r.constants_) prepare(node.block);
    for (const auto& node : r.order_) prepare(node.block);
    for (int b = 0; b < d().size(); ++b) prepare(b);
    flush();
  }

  // jacobian(F, X) sweeps the blocks between X and F through their wired buffers (in its prepare()).
  void attach_jacobians() {
    for (int b = 0; b < d().size(); ++b)
      if (auto* j = dynamic_cast<SignalJacobian*>(&block(b))) j->attach(*result_, b);
  }

  void evaluate_constants() {
    CompiledDiagram& r = *result_;
    for (const auto& node : r.constants_) {
      try {
        block(node.block).output(r.contexts_[node.block]);
      } catch (const std::exception& e) {
        error(entry(node.block).info.location, describe(node.block) + ": " + e.what());
      }
    }
    flush();
  }

  std::unique_ptr<CompiledDiagram> result_;
  std::vector<Diagnostic> diagnostics_;
  std::vector<int> diagnostic_blocks_;  // [diagnostic]: the block it is about, or -1
  std::vector<std::vector<std::optional<Shape>>> output_shapes_, state_shapes_;
  // Per node (block b, derivative order k < node_orders), at b * node_orders + k.
  static constexpr int node_orders = max_derivative_order + 2;
  static size_t node(int b, int k) { return static_cast<size_t>(b) * node_orders + k; }
  std::vector<signed char> zero_;  // -1 not yet known
  std::vector<signed char> constant_;
  std::vector<Mark> marks_;
  std::vector<int> highest_order_;  // per block, among the scheduled nodes
  std::vector<CompiledDiagram::Node> stack_;
  bool loop_found_ = false;
  CompileOptions options_;
  std::vector<std::vector<CompiledDiagram::Node>> loops_to_cut_;  // loops of values found, to be cut
  bool cutting_ = true;
  struct Cut {
    int block;           // the LoopCut
    int blocks;          // in the loop
    std::string members;
  };
  std::vector<Cut> cuts_;
};

std::unique_ptr<CompiledDiagram> compile(Diagram diagram, const CompileOptions& options) {
  std::vector<Diagnostic> errors;
  expand_held_derivatives(diagram, errors);  // a pass on the diagram, before the compiler's own
  if (!errors.empty()) throw DiagramError(std::move(errors));
  DiagramRates rates = resolve_sample_times(diagram, errors);
  if (!errors.empty()) throw DiagramError(std::move(errors));
  std::unique_ptr<CompiledDiagram> compiled = Compiler(std::move(diagram), std::move(rates), options).run();
  if (!compiled->algebraic_blocks_.empty()) compiled->algebraic_ = std::make_unique<AlgebraicSolve>(*compiled);
  compiled->hit_.assign(compiled->rates_.discrete.size(), 0);
  for (DiagramRates& r = compiled->rates_; static_cast<int>(r.of_block.size()) < compiled->diagram_.size();) {
    r.of_block.push_back(SampleTime::continuous());  // a loop's cut
    r.index.push_back(-1);
    compiled->diagram_.block(static_cast<int>(r.of_block.size()) - 1).block->resolve_sample_time(SampleTime::continuous());
  }
  compiled->list_zero_crossings();
  return compiled;
}

}  // namespace terminus

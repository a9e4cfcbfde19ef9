// Sparse matrix sources: identity, Laplacians, tridiagonal matrices and Matrix Market
// files. Each is a constant with a pattern fixed at compile time.
#include "blocks/sparse_patterns.hpp"
#include "core/limits.hpp"
#include "core/registry.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace terminus {
namespace {

constexpr long max_dimension = limits::sparse_dimension;

// n from the parameter, refused before anything is built when the matrix would store more
// than the limit of nonzeros (entries_per_n of them for each unit of n).
long checked_size(const Params& p, const std::string& name, double entries_per_n, long low = 1) {
  const long n = p.integer(name, 1, low, max_dimension);
  if (static_cast<double>(n) * entries_per_n > limits::sparse_nonzeros)
    throw ParameterError(name, "parameter '" + name + "' = " + std::to_string(n) + " would store " +
                                   std::to_string(static_cast<long>(static_cast<double>(n) * entries_per_n)) +
                                   " nonzeros, over the limit of " + std::to_string(static_cast<long>(limits::sparse_nonzeros)));
  return n;
}

// A constant sparse matrix: the value is built in the constructor, its pattern set in prepare.
class SparseConstant : public Block {
 public:
  explicit SparseConstant(SparseMatrix m) : value_(std::move(m)) {
    value_.makeCompressed();
    y_ = declare_output("y", shape_rules::fixed(Shape{value_.rows(), value_.cols(), true}));
  }
  void prepare(const Context& c) override {
    set_sparse_pattern(c, y_, value_);
    output(c);
  }
  void output(const Context& c) override {
    std::copy(value_.valuePtr(), value_.valuePtr() + value_.nonZeros(), c.out_sparse(y_).valuePtr());
  }
  void output_derivative(const Context& c, int order) override {
    SparseMatrix& d = c.dout_sparse(y_, order);
    std::fill(d.valuePtr(), d.valuePtr() + d.nonZeros(), 0.0);
  }
  int derivative_order() const override { return any_order; }

 protected:
  static SparseMatrix from_triplets(Index rows, Index cols, const std::vector<Eigen::Triplet<double>>& t) {
    SparseMatrix m(rows, cols);
    m.setFromTriplets(t.begin(), t.end());
    return m;
  }
  static SparseMatrix tridiagonal(long n, double sub, double diag, double super) {
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<size_t>(3 * n));
    for (long i = 0; i < n; ++i) {
      if (i > 0 && sub != 0) t.emplace_back(i, i - 1, sub);
      if (diag != 0) t.emplace_back(i, i, diag);
      if (i + 1 < n && super != 0) t.emplace_back(i, i + 1, super);
    }
    return from_triplets(n, n, t);
  }

  SparseMatrix value_;
  OutputPort y_;
};

class SparseIdentity final : public SparseConstant {
 public:
  explicit SparseIdentity(const Params& p) : SparseConstant(tridiagonal(checked_size(p, "n", 1, 0), 0, 1, 0)) {}
};
TERMINUS_REGISTER_BLOCK(SparseIdentity, {.name = "speye",
                                         .summary = "sparse identity matrix; `speye(n)`",
                                         .formula = "y = I (n x n, sparse)",
                                         .derivative_rule = "dy = 0",
                                         .outputs = {{"y", "n x n sparse"}},
                                         .params = {{"n", "1", "dimension"}},
                                         .family = "sources"});

class Tridiagonal final : public SparseConstant {
 public:
  explicit Tridiagonal(const Params& p)
      : SparseConstant(tridiagonal(checked_size(p, "n", 3), p.scalar("a", -1.0), p.scalar("b", 2.0), p.scalar("c", -1.0))) {}
};
TERMINUS_REGISTER_BLOCK(Tridiagonal, {.name = "tridiag",
                                      .summary = "sparse tridiagonal matrix; `tridiag(n, a, b, c)`",
                                      .formula = "y(i, i-1) = a, y(i, i) = b, y(i, i+1) = c",
                                      .derivative_rule = "dy = 0",
                                      .outputs = {{"y", "n x n sparse"}},
                                      .params = {{"n", "1", "dimension"},
                                                 {"a", "-1", "sub-diagonal"},
                                                 {"b", "2", "diagonal"},
                                                 {"c", "-1", "super-diagonal"}},
                                      .family = "sources"});

class Laplacian1d final : public SparseConstant {
 public:
  explicit Laplacian1d(const Params& p) : SparseConstant(tridiagonal(checked_size(p, "n", 3), -1, 2, -1)) {}
};
TERMINUS_REGISTER_BLOCK(Laplacian1d, {.name = "laplacian1d",
                                      .summary = "1-D discrete Laplacian (Dirichlet), symmetric positive definite",
                                      .formula = "y = tridiag(n, -1, 2, -1)",
                                      .derivative_rule = "dy = 0",
                                      .outputs = {{"y", "n x n sparse"}},
                                      .params = {{"n", "1", "grid points"}},
                                      .family = "sources"});

// The 5-point Laplacian on an nx x ny grid: kron(I_ny, L_nx) + kron(L_ny, I_nx).
class Laplacian2d final : public SparseConstant {
 public:
  explicit Laplacian2d(const Params& p) : SparseConstant(build(p.integer("nx", 1, 1, 1'000'000), p.integer("ny", 1, 1, 1'000'000))) {}

 private:
  static SparseMatrix build(long nx, long ny) {
    if (5 * static_cast<double>(nx) * static_cast<double>(ny) > limits::sparse_nonzeros)
      throw ParameterError("nx", "parameters nx = " + std::to_string(nx) + " and ny = " + std::to_string(ny) + " would store " +
                                     std::to_string(5 * nx * ny) + " nonzeros, over the limit of " +
                                     std::to_string(static_cast<long>(limits::sparse_nonzeros)));
    const long n = nx * ny;
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<size_t>(5 * n));
    for (long j = 0; j < ny; ++j)
      for (long i = 0; i < nx; ++i) {
        const long k = j * nx + i;
        if (j > 0) t.emplace_back(k, k - nx, -1.0);
        if (i > 0) t.emplace_back(k, k - 1, -1.0);
        t.emplace_back(k, k, 4.0);
        if (i + 1 < nx) t.emplace_back(k, k + 1, -1.0);
        if (j + 1 < ny) t.emplace_back(k, k + nx, -1.0);
      }
    return from_triplets(n, n, t);
  }
};
TERMINUS_REGISTER_BLOCK(Laplacian2d, {.name = "laplacian2d",
                                      .summary = "2-D 5-point discrete Laplacian (Dirichlet), SPD; `laplacian2d(nx, ny)`",
                                      .formula = "y = kron(I_ny, L_nx) + kron(L_ny, I_nx), L_n = tridiag(n, -1, 2, -1)",
                                      .derivative_rule = "dy = 0",
                                      .outputs = {{"y", "nx*ny x nx*ny sparse"}},
                                      .params = {{"nx", "1", "grid points along x"}, {"ny", "1", "grid points along y"}},
                                      .family = "sources"});

// A Matrix Market file (coordinate format: real, integer or pattern; general or symmetric).
class MatrixMarket final : public SparseConstant {
 public:
  explicit MatrixMarket(const Params& p) : SparseConstant(read(p.text("file"))) {}

 private:
  static SparseMatrix read(const std::string& path) {
    auto bad = [&](const std::string& why) { return ParameterError("file", "mmread \"" + path + "\": " + why); };
    std::ifstream in(path);
    if (!in) throw bad("cannot be opened");
    std::string header;
    std::getline(in, header);
    std::istringstream h(header);
    std::string banner, object, format, field, symmetry;
    h >> banner >> object >> format >> field >> symmetry;
    auto lower = [](std::string s) {
      for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      return s;
    };
    if (banner != "%%MatrixMarket" || lower(object) != "matrix") throw bad("not a Matrix Market file");
    if (lower(format) != "coordinate") throw bad("only the coordinate format is supported");
    field = lower(field);
    symmetry = lower(symmetry);
    if (field != "real" && field != "integer" && field != "pattern") throw bad("field '" + field + "' is not supported");
    if (symmetry != "general" && symmetry != "symmetric") throw bad("symmetry '" + symmetry + "' is not supported");
    std::string line;
    while (std::getline(in, line) && (line.empty() || line[0] == '%')) {
    }
    std::istringstream size(line);
    long rows = 0, cols = 0, entries = 0;
    if (!(size >> rows >> cols >> entries) || rows < 0 || cols < 0 || entries < 0 || rows > max_dimension || cols > max_dimension)
      throw bad("bad size line");
    if (static_cast<double>(entries) * (symmetry == "symmetric" ? 2 : 1) > limits::sparse_nonzeros)
      throw bad(std::to_string(entries) + " entries, over the limit of " + std::to_string(static_cast<long>(limits::sparse_nonzeros)) +
                " nonzeros");
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<size_t>(symmetry == "symmetric" ? 2 * entries : entries));
    for (long k = 0; k < entries; ++k) {
      long i = 0, j = 0;
      double v = 1.0;
      if (!(in >> i >> j) || (field != "pattern" && !(in >> v))) throw bad("entry " + std::to_string(k + 1) + " is missing or malformed");
      if (i < 1 || i > rows || j < 1 || j > cols || !std::isfinite(v)) throw bad("entry " + std::to_string(k + 1) + " is out of range");
      t.emplace_back(i - 1, j - 1, v);
      if (symmetry == "symmetric" && i != j) t.emplace_back(j - 1, i - 1, v);
    }
    return from_triplets(rows, cols, t);
  }
};
TERMINUS_REGISTER_BLOCK(MatrixMarket, {.name = "mmread",
                                       .summary = "sparse matrix from a Matrix Market file; `mmread(\"A.mtx\")`",
                                       .formula = "y = the file's matrix (coordinate real/integer/pattern, general/symmetric)",
                                       .derivative_rule = "dy = 0",
                                       .outputs = {{"y", "sparse"}},
                                       .params = {{"file", "", "path, relative to the diagram file", true}},
                                       .family = "sources"});

}  // namespace
}  // namespace terminus

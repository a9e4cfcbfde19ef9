#include "core/operating_point.hpp"

#include "core/output/atomic_file.hpp"
#include "core/provenance.hpp"

#include <boost/crc.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>

namespace terminus {

namespace {

// The format's first line. A change of layout (not of what a part lists: that is checked
// field by field) takes a new version.
constexpr const char* format_line = "terminus operating point, version 1\n";

std::uint32_t crc32(const std::string& bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

const char* kind_name(int kind) {
  switch (kind) {
    case 1: return "a part";
    case 2: return "a real";
    case 3: return "an integer";
    case 4: return "a text";
    case 5: return "reals";
    case 6: return "integers";
    case 7: return "bytes";
    case 8: return "a sparse matrix";
  }
  return "an unknown kind";
}

}  // namespace

StateArchive StateArchive::restoring_from(std::string payload) {
  StateArchive a;
  a.restoring_ = true;
  a.bytes_ = std::move(payload);
  return a;
}

void StateArchive::mismatch(const std::string& why) const {
  throw OperatingPointError("the state file does not belong to this run" + (part_.empty() ? "" : " (in " + part_ + ")") + ": " + why);
}

// (An empty field's data may be a null pointer, which memcpy must not be given.)
void StateArchive::put(const void* data, size_t bytes) {
  if (bytes > 0) bytes_.append(static_cast<const char*>(data), bytes);
}

void StateArchive::get(void* data, size_t bytes) {
  if (bytes > bytes_.size() - read_) mismatch("it ends early");
  if (bytes == 0) return;
  std::memcpy(data, bytes_.data() + read_, bytes);
  read_ += bytes;
}

// Each field: its name's length and name, its kind, its count of elements.
void StateArchive::header(const char* name, Kind kind, std::uint64_t count) {
  const std::uint16_t length = static_cast<std::uint16_t>(std::strlen(name));
  put(&length, sizeof length);
  put(name, length);
  put(&kind, sizeof kind);
  put(&count, sizeof count);
}

// The next field's name, kind and count.
StateArchive::Header StateArchive::next_header() {
  Header h;
  std::uint16_t length = 0;
  get(&length, sizeof length);
  h.name.assign(length, '\0');
  get(h.name.data(), length);
  get(&h.kind, sizeof h.kind);
  get(&h.count, sizeof h.count);
  return h;
}

std::uint64_t StateArchive::expect(const char* name, Kind kind) {
  const Header h = next_header();
  if (h.name != name) mismatch(std::string("expected ") + name + ", found " + h.name);
  if (h.kind != kind)
    mismatch(std::string(name) + " is " + kind_name(static_cast<int>(h.kind)) + " there, " + kind_name(static_cast<int>(kind)) + " here");
  return h.count;
}

void StateArchive::part(const std::string& name) {
  if (!restoring_) return header(name.c_str(), Kind::part, 0);
  part_.clear();
  const Header h = next_header();
  if (h.kind != Kind::part || h.name != name) mismatch("expected the part " + name + ", found " + h.name);
  part_ = name;
}

void StateArchive::operator()(const char* name, double& v) {
  if (!restoring_) {
    header(name, Kind::real, 1);
    return put(&v, sizeof v);
  }
  if (expect(name, Kind::real) != 1) mismatch(std::string(name) + " is not one value");
  get(&v, sizeof v);
}

void StateArchive::operator()(const char* name, long& v) {
  std::int64_t x = v;
  if (!restoring_) {
    header(name, Kind::integer, 1);
    return put(&x, sizeof x);
  }
  if (expect(name, Kind::integer) != 1) mismatch(std::string(name) + " is not one value");
  get(&x, sizeof x);
  v = static_cast<long>(x);
}

void StateArchive::operator()(const char* name, int& v) {
  long x = v;
  (*this)(name, x);
  v = static_cast<int>(x);
}

void StateArchive::operator()(const char* name, bool& v) {
  long x = v;
  (*this)(name, x);
  v = x != 0;
}

void StateArchive::operator()(const char* name, std::string& v) {
  if (!restoring_) {
    header(name, Kind::text, v.size());
    return put(v.data(), v.size());
  }
  const std::uint64_t n = expect(name, Kind::text);
  if (n > bytes_.size() - read_) mismatch("it ends early");
  v.assign(bytes_.data() + read_, n);
  read_ += n;
}

template <class T>
void StateArchive::array(const char* name, Kind kind, std::vector<T>& v) {
  if (!restoring_) {
    header(name, kind, v.size());
    return put(v.data(), v.size() * sizeof(T));
  }
  const std::uint64_t n = expect(name, kind);
  if (n > (bytes_.size() - read_) / sizeof(T)) mismatch("it ends early");
  v.resize(n);
  get(v.data(), n * sizeof(T));
}

void StateArchive::operator()(const char* name, std::vector<double>& v) { array(name, Kind::real_array, v); }
void StateArchive::operator()(const char* name, std::vector<char>& v) { array(name, Kind::byte_array, v); }

void StateArchive::operator()(const char* name, std::vector<signed char>& v) {
  std::vector<char> bytes(v.begin(), v.end());
  array(name, Kind::byte_array, bytes);
  v.assign(bytes.begin(), bytes.end());
}

void StateArchive::operator()(const char* name, std::vector<int>& v) {
  std::vector<std::int64_t> x(v.begin(), v.end());
  array(name, Kind::int_array, x);
  v.assign(x.begin(), x.end());
}

void StateArchive::operator()(const char* name, std::vector<long>& v) {
  std::vector<std::int64_t> x(v.begin(), v.end());
  array(name, Kind::int_array, x);
  v.assign(x.begin(), x.end());
}

// Reals with their shape (a Vector is one column).
void StateArchive::put_reals(const char* name, Index rows, Index cols, const double* data) {
  const std::int64_t shape[2] = {rows, cols};
  header(name, Kind::real_array, static_cast<std::uint64_t>(rows * cols));
  put(shape, sizeof shape);
  put(data, static_cast<size_t>(rows * cols) * sizeof(double));
}

void StateArchive::operator()(const char* name, Vector& v) {
  if (!restoring_) return put_reals(name, v.size(), 1, v.data());
  Matrix m;
  (*this)(name, m);
  if (m.cols() != 1 && m.size() > 0) mismatch(std::string(name) + " is not a vector");
  v = Eigen::Map<const Vector>(m.data(), m.size());
}

void StateArchive::operator()(const char* name, Matrix& v) {
  if (!restoring_) return put_reals(name, v.rows(), v.cols(), v.data());
  const std::uint64_t n = expect(name, Kind::real_array);
  std::int64_t shape[2] = {0, 0};
  get(shape, sizeof shape);
  if (shape[0] < 0 || shape[1] < 0 || static_cast<std::uint64_t>(shape[0]) * static_cast<std::uint64_t>(shape[1]) != n ||
      n > (bytes_.size() - read_) / sizeof(double))
    mismatch(std::string(name) + " has an impossible size");
  v.resize(shape[0], shape[1]);
  get(v.data(), n * sizeof(double));
}

void StateArchive::operator()(const char* name, SparseMatrix& v) {
  v.makeCompressed();
  std::int64_t shape[2] = {v.rows(), v.cols()};
  if (!restoring_) {
    header(name, Kind::sparse, static_cast<std::uint64_t>(v.nonZeros()));
    put(shape, sizeof shape);
    put(v.outerIndexPtr(), static_cast<size_t>(v.outerSize() + 1) * sizeof(int));
    put(v.innerIndexPtr(), static_cast<size_t>(v.nonZeros()) * sizeof(int));
    return put(v.valuePtr(), static_cast<size_t>(v.nonZeros()) * sizeof(double));
  }
  const std::uint64_t nonzeros = expect(name, Kind::sparse);
  get(shape, sizeof shape);
  const size_t left = bytes_.size() - read_;
  if (shape[0] < 0 || shape[1] < 0 || nonzeros > left || static_cast<std::uint64_t>(shape[1]) > left)
    mismatch(std::string(name) + " has an impossible size");
  std::vector<int> outer(static_cast<size_t>(shape[1]) + 1), inner(nonzeros);
  std::vector<double> values(nonzeros);
  get(outer.data(), outer.size() * sizeof(int));
  get(inner.data(), inner.size() * sizeof(int));
  get(values.data(), values.size() * sizeof(double));
  if (outer.front() != 0 || static_cast<std::uint64_t>(outer.back()) != nonzeros) mismatch(std::string(name) + " has a broken pattern");
  for (size_t j = 0; j + 1 < outer.size(); ++j)
    if (outer[j] > outer[j + 1]) mismatch(std::string(name) + " has a broken pattern");
  for (int i : inner)
    if (i < 0 || i >= shape[0]) mismatch(std::string(name) + " has a broken pattern");
  v = Eigen::Map<const SparseMatrix>(shape[0], shape[1], static_cast<Index>(nonzeros), outer.data(), inner.data(), values.data());
}

void StateArchive::operator()(const char* name, std::vector<Vector>& v) {
  long count = static_cast<long>(v.size());
  (*this)((std::string(name) + ".count").c_str(), count);
  if (restoring_) {
    if (count < 0 || static_cast<size_t>(count) > bytes_.size()) mismatch(std::string(name) + " has an impossible size");
    v.resize(static_cast<size_t>(count));
  }
  for (size_t i = 0; i < v.size(); ++i) (*this)((std::string(name) + "[" + std::to_string(i) + "]").c_str(), v[i]);
}

void StateArchive::require(const char* name, const std::string& value) {
  std::string saved = value;
  (*this)(name, saved);
  if (restoring_ && saved != value) mismatch(std::string("its ") + name + " is " + saved + ", this run's " + value);
}

void StateArchive::finish() const {
  if (restoring_ && read_ != bytes_.size()) throw OperatingPointError("the state file does not belong to this run: it holds more than this run has");
}

std::string exact_text(const Eigen::Ref<const Matrix>& value) {
  std::ostringstream out;
  out.precision(17);
  out << value.rows() << "x" << value.cols() << ":";
  for (Index j = 0; j < value.cols(); ++j)
    for (Index i = 0; i < value.rows(); ++i) out << (i + j ? "," : "") << value(i, j);
  if (value.size() <= 8) return out.str();
  ContentHash hash;
  hash.add(out.str());
  return std::to_string(value.rows()) + "x" + std::to_string(value.cols()) + " " + hash.text();
}

void write_operating_point(const std::string& path, const StateArchive& archive) {
  const std::string& payload = archive.payload();
  const std::uint64_t size = payload.size();
  const std::uint32_t crc = crc32(payload);
  write_file_atomically(path, [&](std::ostream& out) {
    out << format_line;
    out.write(reinterpret_cast<const char*>(&size), sizeof size);
    out.write(reinterpret_cast<const char*>(&crc), sizeof crc);
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
  });
}

StateArchive read_operating_point(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw OperatingPointError(path + ": cannot read the state file");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string bytes = text.str();
  const std::string line = format_line;
  if (bytes.compare(0, line.size(), line) != 0) {
    const std::string prefix = "terminus operating point";
    if (bytes.compare(0, prefix.size(), prefix) == 0)
      throw OperatingPointError(path + ": a state file of another version of the format (" +
                                bytes.substr(0, std::min(bytes.find('\n'), size_t{60})) + "); this terminus reads version 1");
    throw OperatingPointError(path + ": not a terminus state file (written by terminus run --save-state)");
  }
  std::uint64_t size = 0;
  std::uint32_t crc = 0;
  const size_t head = line.size() + sizeof size + sizeof crc;
  if (bytes.size() < head) throw OperatingPointError(path + ": the state file is truncated (it ends in its header)");
  std::memcpy(&size, bytes.data() + line.size(), sizeof size);
  std::memcpy(&crc, bytes.data() + line.size() + sizeof size, sizeof crc);
  if (bytes.size() - head != size)
    throw OperatingPointError(path + ": the state file is " + (bytes.size() - head < size ? "truncated" : "longer than it says") + ": " +
                              std::to_string(bytes.size() - head) + " bytes of state where its header says " + std::to_string(size));
  std::string payload = bytes.substr(head);
  if (crc32(payload) != crc) throw OperatingPointError(path + ": the state file is corrupt: its checksum (CRC-32) does not match its contents");
  return StateArchive::restoring_from(std::move(payload));
}

}  // namespace terminus

// Operating points, as Simulink names them: the complete state of a run at an accepted step
// (states, discrete states, modes, the solver's step size and history, the log's position, the
// random streams), saved so that a run resumes exactly, bitwise, where it stopped.
//
// Every part of the engine that keeps state from step to step lists it once, in a method
// `operating_point(StateArchive&)` that both saves and restores (the archive says which, as
// serialisation libraries' archives do): what is saved and what is restored cannot drift apart.
// Restoring checks each field's name, kind and size against what the saving run wrote.
#pragma once

#include "core/error.hpp"
#include "core/value.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace terminus {

// A state file that cannot be resumed: truncated, corrupt, of another version, or of another
// diagram, other parameters or other settings. Bad input: exit code 2.
struct OperatingPointError : UsageError {
  using UsageError::UsageError;
};

class StateArchive {
 public:
  // An archive to save into.
  StateArchive() = default;
  // An archive to restore from: the payload of a file that read_operating_point() checked.
  static StateArchive restoring_from(std::string payload);

  bool restoring() const { return restoring_; }

  // A named part (a solver, a block): restoring, the next part must be this one.
  void part(const std::string& name);
  // Fields: saved, or overwritten from the archive.
  void operator()(const char* name, double& v);
  void operator()(const char* name, long& v);
  void operator()(const char* name, int& v);
  void operator()(const char* name, bool& v);
  void operator()(const char* name, std::string& v);
  void operator()(const char* name, Vector& v);
  void operator()(const char* name, Matrix& v);
  void operator()(const char* name, SparseMatrix& v);  // its pattern and values
  void operator()(const char* name, std::vector<int>& v);
  void operator()(const char* name, std::vector<long>& v);
  void operator()(const char* name, std::vector<char>& v);
  void operator()(const char* name, std::vector<signed char>& v);
  void operator()(const char* name, std::vector<double>& v);
  void operator()(const char* name, std::vector<Vector>& v);
  template <size_t N>
  void operator()(const char* name, std::array<Vector, N>& v) {
    for (size_t i = 0; i < N; ++i) (*this)((std::string(name) + "[" + std::to_string(i) + "]").c_str(), v[i]);
  }
  // A value that must be the same in the resuming run (the diagram's fingerprint, a size):
  // restoring, a different one is an OperatingPointError that says what differs.
  void require(const char* name, const std::string& value);

  // Restoring: throws unless every field was read.
  void finish() const;
  const std::string& payload() const { return bytes_; }

 private:
  enum class Kind : std::uint8_t { part = 1, real, integer, text, real_array, int_array, byte_array, sparse };
  struct Header {
    std::string name;
    Kind kind{};
    std::uint64_t count = 0;
  };
  void header(const char* name, Kind kind, std::uint64_t count);
  Header next_header();
  std::uint64_t expect(const char* name, Kind kind);
  void put(const void* data, size_t bytes);
  void put_reals(const char* name, Index rows, Index cols, const double* data);
  void get(void* data, size_t bytes);
  template <class T>
  void array(const char* name, Kind kind, std::vector<T>& v);
  [[noreturn]] void mismatch(const std::string& why) const;

  bool restoring_ = false;
  std::string bytes_;
  size_t read_ = 0;
  std::string part_;  // the part being read, for messages
};

// A value as a state file's identity holds it, exactly: "2x1:0.5,1e-06", or for more than 8
// elements its shape and a hash of that text ("4x4 fnv1a64:...").
std::string exact_text(const Eigen::Ref<const Matrix>& value);

// The file: a line naming the format and its version, the payload's size and CRC-32, the
// payload. Written atomically (a crash while saving leaves the previous file).
void write_operating_point(const std::string& path, const StateArchive& archive);
// Throws OperatingPointError for a file that is missing, truncated, corrupt or of another version.
StateArchive read_operating_point(const std::string& path);

}  // namespace terminus

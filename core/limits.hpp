// The documented limits on a diagram's sizes (README, "Limits"), in one place. The front end,
// the compiler and the sparse sources check against them before memory is taken, so that an
// input too large is a located error, never a std::bad_alloc or minutes of swapping.
#pragma once

#include <cstddef>

namespace terminus::limits {

inline constexpr double signal_elements = 1e7;      // a dense signal or state, rows x cols (80 MB)
inline constexpr double sparse_nonzeros = 1e7;      // the stored entries of a sparse signal
inline constexpr long sparse_dimension = 100'000'000;  // the rows or columns of a sparse signal
inline constexpr size_t blocks = 1'000'000;         // blocks in a diagram, after instantiation
inline constexpr long algebraic_unknowns = 4000;     // solved by a dense Newton matrix at each evaluation (128 MB)

// The memory this machine can give a run now (MemAvailable, else the physical memory), in bytes.
double available_memory();

}  // namespace terminus::limits

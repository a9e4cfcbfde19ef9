// What a compilation may do beyond the diagram itself, set by `simulate` (the settings table).
#pragma once

#include <string>

namespace terminus {

// The factorisations of a linear solve (solve's `method`; linear/linear_solvers.hpp makes
// them): "auto" chooses among the others from the matrix (linear/factorisation_choice.hpp).
inline constexpr const char* factorisation_names[] = {"auto", "lu", "klu", "umfpack", "cholmod", nullptr};

struct CompileOptions {
  // A loop of blocks that feed through (an algebraic loop) is cut, at its smallest signal, and
  // solved as an algebraic constraint there, with a note naming it (Simulink's default); false
  // rejects it (`simulate algebraic_loops = error`).
  bool solve_algebraic_loops = true;
  // The factorisation of every sparse linear solve whose own method is "auto" (`simulate
  // factorisation = umfpack`); "auto" leaves each to the automatic choice.
  std::string factorisation = "auto";
  // Signals share the storage of the state and of dx/dt where they can (an integrator's output
  // is its state, its only input is dx/dt: core/shared_buffers.cpp); false gives every signal
  // storage of its own. The results are the same bit for bit; sharing saves copies.
  bool share_buffers = true;

  bool operator==(const CompileOptions&) const = default;
};

}  // namespace terminus

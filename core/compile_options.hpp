// What a compilation may do beyond the diagram itself, set by `simulate` (the settings table).
#pragma once

namespace terminus {

struct CompileOptions {
  // A loop of blocks that feed through (an algebraic loop) is cut, at its smallest signal, and
  // solved as an algebraic constraint there, with a note naming it (Simulink's default); false
  // rejects it (`simulate algebraic_loops = error`).
  bool solve_algebraic_loops = true;
};

}  // namespace terminus

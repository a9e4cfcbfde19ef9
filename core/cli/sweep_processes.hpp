// The sweep's cases across processes: each case in a child process (of one of MPI's ranks when
// mpirun started this one, OpenMPI; else of this process, --jobs at a time), so that a case
// that crashes or is killed is reported in the table and the others complete. The child is this
// program started afresh on the sweep's own command line and `--case k`: it runs case k alone
// (run_sweep_case_here) and writes that case's row on its stdout.
#pragma once

#include "core/sweep.hpp"

#include <string>
#include <vector>

namespace terminus {

// True when mpirun started this process (its environment says so).
bool launched_by_mpirun();

// Runs every case whose `wanted` entry is set over the ranks of MPI_COMM_WORLD: rank 0 hands
// out one case at a time to whichever rank asks (dynamic scheduling) and gathers each case's
// table row; ranks 1.. run them, each in a child process. With one rank, rank 0 runs them so
// itself. Returns true on rank 0, which then holds every result in `cases`; false on the
// others. Throws UsageError where this terminus was built without MPI.
bool run_sweep_over_mpi(const std::vector<SweepAxis>& axes, std::vector<SweepCase>& cases, const std::vector<char>& wanted,
                        const std::vector<std::string>& command, bool quiet);

// Runs case k in a child process, `command` (this sweep's command line) with `--case k`, and
// returns its table row (sweep_rows_csv); a child killed by a signal, or one that ended without
// its row, gives a row whose status says so. With `announce`, says on stderr
// "case k of n<where> (process PID)" as the child starts.
std::string run_sweep_case_in_child(const std::vector<SweepAxis>& axes, std::vector<SweepCase>& cases, size_t k,
                                    const std::vector<std::string>& command, bool announce, const std::string& where = "");

// What the child does: runs case k in this process and returns its row, saying on stderr why
// where the case did not complete.
std::string run_sweep_case_here(const std::vector<SweepAxis>& axes, std::vector<SweepCase>& cases, size_t k, const SweepLoader& load);

}  // namespace terminus

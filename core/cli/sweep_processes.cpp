#include "core/cli/sweep_processes.hpp"

#include "core/error.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#if TERMINUS_HAVE_MPI
#include <mpi.h>
#endif

namespace terminus {

bool launched_by_mpirun() { return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_RANK"); }

std::string run_sweep_case_in_child(const std::vector<SweepAxis>& axes, std::vector<SweepCase>& cases, size_t k, const SweepLoader& load,
                                    bool announce, const std::string& where) {
  const auto start = std::chrono::steady_clock::now();
  int pipe_ends[2];
  if (pipe(pipe_ends) != 0) throw std::runtime_error(std::string("cannot make a pipe for a sweep case: ") + std::strerror(errno));
  std::fflush(nullptr);
  const pid_t child = fork();
  if (child < 0) throw std::runtime_error(std::string("cannot start a process for a sweep case: ") + std::strerror(errno));
  if (child == 0) {  // the case's own process: it runs the case, writes its row and ends
    close(pipe_ends[0]);
    std::signal(SIGINT, SIG_DFL);
    try {
      run_sweep_case(cases[k], load, nullptr);
    } catch (const std::exception& e) {
      cases[k].status = "failed";
      cases[k].message = e.what();
    }
    std::string row = sweep_rows_csv(axes, cases, {k});
    if (cases[k].status != "completed") std::fprintf(stderr, "error: case %zu: %s\n", k, cases[k].message.c_str());
    for (size_t written = 0; written < row.size();) {
      const ssize_t n = write(pipe_ends[1], row.data() + written, row.size() - written);
      if (n <= 0) _exit(3);
      written += static_cast<size_t>(n);
    }
    _exit(0);
  }
  close(pipe_ends[1]);
  if (announce) std::fprintf(stderr, "case %zu of %zu%s (process %ld)\n", k, cases.size(), where.c_str(), static_cast<long>(child));
  std::string row;
  char buffer[4096];
  for (ssize_t n; (n = read(pipe_ends[0], buffer, sizeof buffer)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    row.append(buffer, static_cast<size_t>(n));
  }
  close(pipe_ends[0]);
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !row.empty()) return row;
  SweepCase& c = cases[k];
  c.status = WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status)) : "ended with exit status " + std::to_string(WEXITSTATUS(status));
  c.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return sweep_rows_csv(axes, cases, {k});
}

#if TERMINUS_HAVE_MPI

namespace {

constexpr int result_tag = 1, assignment_tag = 2;
constexpr long no_more_cases = -1;

// Rank 0: gives the next wanted case to whichever rank reports (a rank's first report is
// empty), and reads each report into `cases`.
void hand_out(std::vector<SweepCase>& cases, const std::vector<char>& wanted, int ranks) {
  std::vector<char> read(cases.size(), 0);
  size_t next = 0;
  for (int working = ranks - 1; working > 0;) {
    MPI_Status status;
    MPI_Probe(MPI_ANY_SOURCE, result_tag, MPI_COMM_WORLD, &status);
    int size = 0;
    MPI_Get_count(&status, MPI_CHAR, &size);
    std::string report(static_cast<size_t>(size), '\0');
    MPI_Recv(report.data(), size, MPI_CHAR, status.MPI_SOURCE, result_tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (!report.empty()) read_sweep_shard(report, "the report of rank " + std::to_string(status.MPI_SOURCE), cases, read);
    while (next < cases.size() && !wanted[next]) ++next;
    long assignment = next < cases.size() ? static_cast<long>(next++) : no_more_cases;
    if (assignment == no_more_cases) --working;
    MPI_Send(&assignment, 1, MPI_LONG, status.MPI_SOURCE, assignment_tag, MPI_COMM_WORLD);
  }
}

// Ranks 1..: asks for a case, runs it in a child process, reports its row with the next request.
void work(const std::vector<SweepAxis>& axes, std::vector<SweepCase>& cases, const SweepLoader& load, int rank, bool quiet) {
  std::string report;
  for (;;) {
    MPI_Send(report.data(), static_cast<int>(report.size()), MPI_CHAR, 0, result_tag, MPI_COMM_WORLD);
    long k = no_more_cases;
    MPI_Recv(&k, 1, MPI_LONG, 0, assignment_tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (k == no_more_cases) return;
    report = run_sweep_case_in_child(axes, cases, static_cast<size_t>(k), load, !quiet, " on rank " + std::to_string(rank));
  }
}

}  // namespace

bool run_sweep_over_mpi(const std::vector<SweepAxis>& axes, std::vector<SweepCase>& cases, const std::vector<char>& wanted,
                        const SweepLoader& load, bool quiet) {
  MPI_Init(nullptr, nullptr);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (ranks == 1) {
    std::vector<char> read(cases.size(), 0);
    for (size_t k = 0; k < cases.size(); ++k)
      if (wanted[k]) {
        read_sweep_shard(run_sweep_case_in_child(axes, cases, k, load, !quiet, " on rank 0"), "case " + std::to_string(k), cases, read);
      }
  } else if (rank == 0) {
    hand_out(cases, wanted, ranks);
  } else {
    work(axes, cases, load, rank, quiet);
  }
  MPI_Finalize();
  return rank == 0;
}

#else

bool run_sweep_over_mpi(const std::vector<SweepAxis>&, std::vector<SweepCase>&, const std::vector<char>&, const SweepLoader&, bool) {
  throw UsageError("this terminus was built without MPI (CMake found no OpenMPI, Debian's libopenmpi-dev): run the sweep "
                   "with --jobs on one machine, or as a job array with --shard and --merge");
}

#endif

}  // namespace terminus

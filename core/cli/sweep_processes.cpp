#include "core/cli/sweep_processes.hpp"

#include "core/error.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#if TERMINUS_HAVE_MPI
#include <mpi.h>
#endif

namespace terminus {

bool launched_by_mpirun() { return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_RANK"); }

namespace {

// The file this process runs (its name, as `ps` shows the children, stays terminus's).
const std::string& this_program() {
  static const std::string path = [] {
    std::error_code error;
    const auto file = std::filesystem::read_symlink("/proc/self/exe", error);
    return error ? std::string("/proc/self/exe") : file.string();
  }();
  return path;
}

}  // namespace

std::string run_sweep_case_in_child(const std::vector<SweepAxis>& axes, std::vector<SweepCase>& cases, size_t k,
                                    const std::vector<std::string>& command, bool announce, const std::string& where) {
  const auto start = std::chrono::steady_clock::now();
  // Close-on-exec: a child started meanwhile by another thread must not hold this pipe open.
  int pipe_ends[2];
  if (pipe2(pipe_ends, O_CLOEXEC) != 0) throw std::runtime_error(std::string("cannot make a pipe for a sweep case: ") + std::strerror(errno));
  std::vector<std::string> arguments = command;
  arguments.insert(arguments.end(), {"--case", std::to_string(k)});
  std::vector<char*> argv;
  for (std::string& a : arguments) argv.push_back(a.data());
  argv.push_back(nullptr);
  // A new program, not a fork of this one: a fork copies the locks other threads (the other
  // workers, MPI's progress threads, a sanitizer's allocator) held at that moment, and a child
  // that needs one waits for ever. posix_spawn starts the child with nothing but this call.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_ends[1], STDOUT_FILENO);  // the row, on its stdout
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);  // Ctrl-C ends the case, as it would a run
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF);
  std::fflush(nullptr);
  pid_t child = 0;
  const int spawned = posix_spawn(&child, this_program().c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  close(pipe_ends[1]);
  if (spawned != 0) {
    close(pipe_ends[0]);
    throw std::runtime_error(std::string("cannot start a process for a sweep case: ") + std::strerror(spawned));
  }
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

std::string run_sweep_case_here(const std::vector<SweepAxis>& axes, std::vector<SweepCase>& cases, size_t k, const SweepLoader& load) {
  try {
    run_sweep_case(cases[k], load, nullptr);
  } catch (const std::exception& e) {
    cases[k].status = "failed";
    cases[k].message = e.what();
  }
  if (cases[k].status != "completed") std::fprintf(stderr, "error: case %zu: %s\n", k, cases[k].message.c_str());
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
void work(const std::vector<SweepAxis>& axes, std::vector<SweepCase>& cases, const std::vector<std::string>& command, int rank, bool quiet) {
  std::string report;
  for (;;) {
    MPI_Send(report.data(), static_cast<int>(report.size()), MPI_CHAR, 0, result_tag, MPI_COMM_WORLD);
    long k = no_more_cases;
    MPI_Recv(&k, 1, MPI_LONG, 0, assignment_tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (k == no_more_cases) return;
    report = run_sweep_case_in_child(axes, cases, static_cast<size_t>(k), command, !quiet, " on rank " + std::to_string(rank));
  }
}

}  // namespace

bool run_sweep_over_mpi(const std::vector<SweepAxis>& axes, std::vector<SweepCase>& cases, const std::vector<char>& wanted,
                        const std::vector<std::string>& command, bool quiet) {
  MPI_Init(nullptr, nullptr);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (ranks == 1) {
    std::vector<char> read(cases.size(), 0);
    for (size_t k = 0; k < cases.size(); ++k)
      if (wanted[k]) {
        read_sweep_shard(run_sweep_case_in_child(axes, cases, k, command, !quiet, " on rank 0"), "case " + std::to_string(k), cases, read);
      }
  } else if (rank == 0) {
    hand_out(cases, wanted, ranks);
  } else {
    work(axes, cases, command, rank, quiet);
  }
  MPI_Finalize();
  return rank == 0;
}

#else

bool run_sweep_over_mpi(const std::vector<SweepAxis>&, std::vector<SweepCase>&, const std::vector<char>&, const std::vector<std::string>&, bool) {
  throw UsageError("this terminus was built without MPI (CMake found no OpenMPI, Debian's libopenmpi-dev): run the sweep "
                   "with --jobs on one machine, or as a job array with --shard and --merge");
}

#endif

}  // namespace terminus

#include "core/output/gnuplot.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

namespace terminus {

std::string gnuplot_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

void run_gnuplot(const std::string& script) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path();
  const std::string base = (dir / ("terminus-plot-" + std::to_string(::getpid()) + "-" + std::to_string(++counter))).string();
  const std::string script_path = base + ".gp", log_path = base + ".log";
  std::ofstream(script_path) << script;
  const std::string command = "gnuplot " + script_path + " >" + log_path + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream log(log_path);
  std::stringstream messages;
  messages << log.rdbuf();
  std::remove(script_path.c_str());
  std::remove(log_path.c_str());
  if (status != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error(WIFEXITED(status) && WEXITSTATUS(status) == 127 ? "gnuplot is not installed (Debian package gnuplot-nox)"
                                                                             : "gnuplot failed: " + messages.str());
  }
}

}  // namespace terminus

#include "core/limits.hpp"

#include <fstream>
#include <string>
#include <unistd.h>

namespace terminus::limits {

double available_memory() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  double kilobytes = 0;
  while (meminfo >> key >> kilobytes) {
    if (key == "MemAvailable:") return 1024 * kilobytes;
    meminfo.ignore(64, '\n');
  }
  return static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

}  // namespace terminus::limits

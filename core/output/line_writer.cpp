#include "core/output/line_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

namespace terminus {

namespace {

bool write_all(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

// Every descriptor but 0, 1, 2, a and b closed: the child holds no other writer's socket open.
void close_all_but(int a, int b) {
  if (a > b) std::swap(a, b);
  if (a > 3) ::close_range(3, static_cast<unsigned>(a - 1), 0);
  if (b > a + 1) ::close_range(static_cast<unsigned>(a + 1), static_cast<unsigned>(b - 1), 0);
  ::close_range(static_cast<unsigned>(b + 1), ~0u, 0);
}

// The child: what arrives on the socket goes to the file up to its last complete line. Only
// system calls here (the parent may have other threads, whose locks a fork copies held).
[[noreturn]] void write_whole_lines(int socket, int file) {
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) std::signal(s, SIG_IGN);  // it ends when the socket does
  size_t capacity = size_t{1} << 20, held = 0;
  void* mapped = ::mmap(nullptr, capacity, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (mapped == MAP_FAILED) ::_exit(1);
  char* buffer = static_cast<char*>(mapped);
  for (;;) {
    if (held == capacity) {  // a line longer than the buffer: a larger one
      mapped = ::mremap(buffer, capacity, 2 * capacity, MREMAP_MAYMOVE);
      if (mapped == MAP_FAILED) ::_exit(1);
      buffer = static_cast<char*>(mapped);
      capacity *= 2;
    }
    const ssize_t n = ::read(socket, buffer + held, capacity - held);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(n == 0 ? 0 : 1);  // closed: a line cut short by the sender's death is dropped
    const size_t before = held;  // the buffer holds no line end before here
    held += static_cast<size_t>(n);
    size_t whole = held;
    while (whole > before && buffer[whole - 1] != '\n') --whole;
    if (whole == before) continue;  // no line ended in what arrived
    if (!write_all(file, buffer, whole)) ::_exit(1);
    std::memmove(buffer, buffer + whole, held - whole);
    held -= whole;
  }
}

}  // namespace

LineWriter::~LineWriter() {
  try {
    close();
  } catch (...) {  // a destructor does not throw; close() reports
  }
}

void LineWriter::open(const std::string& path) {
  close();
  path_ = path;
  const int file = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (file < 0) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  ::flock(file, LOCK_EX);  // held by the child's descriptor until it exits
  int ends[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends) != 0) {
    ::close(file);
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  }
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(ends[0]);
    close_all_but(ends[1], file);
    write_whole_lines(ends[1], file);
  }
  const int error = errno;
  ::close(ends[1]);
  ::close(file);
  if (child < 0) {
    ::close(ends[0]);
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(error));
  }
  socket_ = ends[0];
  child_ = child;
}

void LineWriter::write(const std::string& text) {
  const char* data = text.data();
  size_t size = text.size();
  while (size > 0) {
    const ssize_t n = ::send(socket_, data, size, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("cannot write '" + path_ + "': its writer stopped");
    data += n;
    size -= static_cast<size_t>(n);
  }
}

void LineWriter::close() {
  if (socket_ < 0) return;
  ::close(socket_);
  socket_ = -1;
  int status = 0;
  while (::waitpid(child_, &status, 0) < 0 && errno == EINTR) {
  }
  child_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error("cannot write '" + path_ + "'");
}

}  // namespace terminus

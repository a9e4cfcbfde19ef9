// A text file that only ever holds whole lines, even if the process writing it is killed.
//
// A write() to a file that a SIGKILL interrupts can stop at any page, leaving a line cut short
// (Linux checks for a fatal signal between the pages it copies). So the lines go through a
// socket to a small child process, forked at open(), which writes to the file only the lines
// it has received whole. If this process dies, the child sees the socket close, writes what
// is whole and exits; while it runs it holds an flock(2) on the file, so a reader can wait
// for it (`flock FILE true`).
#pragma once

#include <string>
#include <sys/types.h>

namespace terminus {

class LineWriter {
 public:
  LineWriter() = default;
  ~LineWriter();  // closes, waiting for the child
  LineWriter(const LineWriter&) = delete;
  LineWriter& operator=(const LineWriter&) = delete;

  // Creates or truncates path and starts the child. Throws std::runtime_error naming the path.
  void open(const std::string& path);
  // Sends text, which should end at the end of a line; the child writes it as it arrives.
  void write(const std::string& text);
  // Waits for the child to write everything sent; throws if it could not.
  void close();
  bool is_open() const { return socket_ >= 0; }

 private:
  std::string path_;
  int socket_ = -1;
  pid_t child_ = -1;
};

}  // namespace terminus

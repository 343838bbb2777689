#pragma once
// Line-oriented output file with checked writes, shared by `sweep --out` and
// `optimise --history`: every failure (cannot open, disk full, I/O error) throws a one-line
// error naming the option and the file, never a silent truncation.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "io/files.hpp"

namespace wavecat::app {

class CheckedLineWriter {
 public:
  /// option: the CLI option named in errors ("--out"); flush_each_line: flush after every line
  /// (a file someone watches while it grows).
  CheckedLineWriter(std::string option, const std::string& path, bool append, bool flush_each_line)
      : option_(std::move(option)), path_(path), flush_each_line_(flush_each_line) {
    f_ = open_output_file(path, append);  // /dev/stdout: through the descriptor, not reopened
    if (!f_) {
      const int err = errno;
      require_output_directory(path, option_);  // a missing or non-directory parent, named
      errno = err;
      fail("cannot open for writing");
    }
  }
  CheckedLineWriter(const CheckedLineWriter&) = delete;
  CheckedLineWriter& operator=(const CheckedLineWriter&) = delete;
  ~CheckedLineWriter() {
    if (f_) std::fclose(f_);
  }
  void line(const std::string& s) {
    if (std::fwrite(s.data(), 1, s.size(), f_) != s.size() || std::fputc('\n', f_) == EOF)
      fail("write failed");
    if (flush_each_line_) flush();
  }
  void flush() {
    if (std::fflush(f_) != 0 || std::ferror(f_)) fail("write failed");
  }
  void close() {
    flush();
    std::FILE* f = f_;
    f_ = nullptr;
    if (std::fclose(f) != 0) fail("write failed");
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    const int err = errno;
    throw std::runtime_error(option_ + " " + path_ + ": " + what +
                             (err ? std::string(" (") + std::strerror(err) + ")" : ""));
  }
  std::string option_, path_;
  bool flush_each_line_ = false;
  std::FILE* f_ = nullptr;
};

}  // namespace wavecat::app

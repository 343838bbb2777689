#pragma once
// File helpers shared by every reader and writer: TOML parsing with one-line FILE:LINE:COL
// errors, and atomic writes (temporary file + rename, so no half-written output is left).
#include <cstddef>
#include <string>
#include <toml++/toml.h>

namespace wavecat {

/// "FILE:LINE:COL" of a TOML source position.
std::string toml_where(const std::string& path, const toml::source_region& r);

/// Parses a TOML file. Throws std::runtime_error "FILE: file not found" or
/// "FILE:LINE:COL: message" for syntax errors.
toml::table parse_toml_file(const std::string& path);

/// Writes text to path.tmp and renames it over path; removes the temporary and throws
/// std::runtime_error "PATH: cannot write file (...)" on any failure.
void write_file_atomically(const std::string& path, const std::string& text);

/// Throws std::runtime_error "PATH: file not found", or "PATH: is a directory, not a file", unless
/// path names a regular file (or a link to one). A non-empty `option` (the CLI option that named
/// the file, "--sea-states") prefixes the message: "OPTION PATH: ...".
void require_regular_file(const std::string& path, const std::string& option = "");

/// Throws std::runtime_error "PATH: cannot write file (directory DIR does not exist)" (or "(DIR is
/// not a directory)") when the directory PATH would be written into is missing: the usual cause
/// of a failed write, checked by write_file_atomically and, before long work whose result would
/// be lost, by its callers. `option` prefixes the message as for require_regular_file.
void require_output_directory(const std::string& path, const std::string& option = "");

/// Whether two paths name the same file: the same inode when both exist, else the same
/// normalised absolute path.
bool same_file(const std::string& a, const std::string& b);

/// While alive, holds an exclusive advisory lock (flock) on the output file `path`, created empty
/// when missing, so that a second command writing the same file fails at once instead of
/// interleaving its rows with the first one's (two sweeps on one --out left duplicated rows, and
/// a --resume of a file still being written read a moving target). Throws std::runtime_error
/// "OPTION PATH: another wavecat process is writing this file ...". A file that cannot be opened
/// or locked (missing directory, a filesystem without locks) is left to the writer's own error:
/// the lock guards against a second writer, it is not a precondition of writing. Released when
/// destroyed or when the process ends (the kernel drops flock locks with the descriptor).
class OutputFileLock {
 public:
  OutputFileLock(const std::string& option, const std::string& path);
  ~OutputFileLock();
  OutputFileLock(const OutputFileLock&) = delete;
  OutputFileLock& operator=(const OutputFileLock&) = delete;

 private:
  int fd_ = -1;
};

/// While alive, removes `path` if the process is ended by SIGINT, SIGTERM or SIGHUP (then dies of
/// that signal as it would have), so an interrupted write leaves no temporary file behind (a
/// killed 10,000 s simulate left a 2.4 GB run.csv.tmp). One path at a time; not copyable.
class TempFileGuard {
 public:
  explicit TempFileGuard(const std::string& path);
  ~TempFileGuard();
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;

 private:
  bool owns_ = false;
};

/// While alive, a SIGINT, SIGTERM or SIGHUP first writes one line to stderr,
///   HEAD <done> of <total> TAIL
/// (e.g. "wavecat sweep: interrupted after 135 of 1100 cases; ... --resume"), then the process
/// dies of the signal as it would have. For long runs whose output is kept row by row: the user
/// learns what is in the file and how to go on. Signals the shell ignores stay ignored. One at a
/// time; not copyable. `progress` may be called from any thread (async-signal-safe counters).
class InterruptNotice {
 public:
  InterruptNotice(const std::string& head, std::size_t total, const std::string& tail);
  ~InterruptNotice();
  InterruptNotice(const InterruptNotice&) = delete;
  InterruptNotice& operator=(const InterruptNotice&) = delete;
  static void progress(std::size_t done);

 private:
  bool owns_ = false;
};

}  // namespace wavecat

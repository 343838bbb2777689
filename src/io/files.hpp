#pragma once
// File helpers shared by every reader and writer: TOML parsing with one-line FILE:LINE:COL
// errors, and atomic writes (temporary file + rename, so no half-written output is left).
#include <cstddef>
#include <cstdio>
#include <streambuf>
#include <string>
#include <utility>
#include <vector>
#include <toml++/toml.h>

namespace wavecat {

/// "FILE:LINE:COL" of a TOML source position.
std::string toml_where(const std::string& path, const toml::source_region& r);

/// Parses a TOML file. Throws std::runtime_error "FILE: file not found" or
/// "FILE:LINE:COL: message" for syntax errors.
toml::table parse_toml_file(const std::string& path);

/// Where a whole-file output named `path` really goes. Regular files (new or existing) are
/// written to a temporary beside them and renamed over them, so no half-written file is left;
/// that rename must not turn something else into a plain file, so:
///  * a symbolic link is followed hop by hop (its target is replaced, the link stays; a dangling
///    link creates its target);
///  * a descriptor of this process named as a file (/dev/stdout, /dev/stderr, /dev/fd/N,
///    /proc/self/fd/N) is written in place through that descriptor (`fd`): not reopened, so a
///    file the shell opened with `>>` keeps its contents and the later stdout lines follow;
///  * an existing device, FIFO or socket (/dev/null, a named pipe) is written in place
///    (`in_place`): `simulate --out /dev/null` used to replace /dev/null itself;
///  * an existing regular file that wavecat did not write is refused (its first line is not
///    "# wavecat COMMAND: ...", the coefficients' or the report's): the bundled data, a vessel
///    file, the declaration, a source file or the program itself are never overwritten; so is one
///    another process holds an OutputFileLock on (a running sweep), and a directory this user
///    may not create files in (checked before the work, not after it);
///  * an existing directory, or a regular file this user may not write (mode 444), is refused:
///    the rename needs only the directory's permission and silently overwrote such files. (As
///    root, which may write any file, a read-only file is replaced like `cp` would, keeping its
///    owner and mode.)
/// Throws std::runtime_error "OPTION PATH: ..." for the refusals and for a missing directory.
struct OutputTarget {
  std::string path;       ///< the file to replace or write (links resolved)
  bool in_place = false;  ///< write into it directly (not a regular file, or a descriptor)
  int fd = -1;            ///< in place through this descriptor of the process (else -1)
  bool exists = false;    ///< a regular file is there now (its mode and owner are kept)
  unsigned mode = 0;      ///< its permission bits (0777 part)
  unsigned uid = 0, gid = 0;
};
/// What a wavecat output file is, read from its first line: a table (CSV of simulate, sweep,
/// balance, optimise --history, sweep --summary: "# wavecat CMD ..."), a vessel file written by
/// `optimise --out-vessel` ("# wavecat optimise: best design ..."), a coefficients file or a
/// calibration report (calibrate). Any: an empty file, or no expectation.
/// Table: a "# wavecat ..." CSV of no command below. Each command's CSV is its own kind, told by
/// its first line, so one does not silently replace another (`balance --out` over a sweep's
/// file; session-23 probe).
enum class OutputKind { Any, Table, Vessel, Coefficients, Report, Simulate, Sweep, SweepSummary, Balance, History };
/// The kind of the text whose first line is `first_line` (Any when it is not a wavecat output).
OutputKind output_kind_of(const std::string& first_line);
const char* output_kind_name(OutputKind k);  ///< "table (CSV)", "vessel file", ...

/// `only_wavecat_outputs` false skips the first-line check (a caller that checks the file's kind
/// itself, as `sweep --resume` does with a more specific message). `kind` (not Any): an existing
/// wavecat output of another kind is refused too, so a mistyped `--out` does not turn the
/// shipped coefficients or an optimised vessel into a CSV (session-21 review; before, any file
/// wavecat had written could be replaced by any of its outputs).
OutputTarget resolve_output(const std::string& path, const std::string& option = "", bool only_wavecat_outputs = true,
                            OutputKind kind = OutputKind::Any);

/// Lets resolve_output replace the existing file `path` although wavecat did not write it: for an
/// explicit in-place update (`optimise --vessel F --out-vessel F`). For the rest of the process.
void permit_replacing(const std::string& path);

/// Opens an in-place target (OutputTarget::in_place) for writing: a dup of its descriptor
/// (fdopen: nothing truncated, the descriptor's offset shared), else fopen(path, "wb"). nullptr
/// with errno set on failure. The caller fcloses it (which closes the dup only).
std::FILE* open_in_place(const OutputTarget& target);

/// fopen(path, append ? "ab" : "wb"), except that a descriptor named as a file (/dev/stdout, ...)
/// is written through a dup of it rather than reopened (reopening truncates the file a shell
/// redirected it to). For line-by-line outputs (sweep --out, optimise --history).
std::FILE* open_output_file(const std::string& path, bool append);

/// A std::streambuf writing to a C stream, for in-place outputs written with operator<<.
class StdioStreamBuf : public std::streambuf {
 public:
  explicit StdioStreamBuf(std::FILE* f) : f_(f) {}

 protected:
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    return std::fputc(traits_type::to_char_type(c), f_) == EOF ? traits_type::eof() : c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    return static_cast<std::streamsize>(std::fwrite(s, 1, static_cast<std::size_t>(n), f_));
  }
  int sync() override { return std::fflush(f_) == 0 ? 0 : -1; }

 private:
  std::FILE* f_;
};

/// The temporary a whole-file output is written to before its rename: PATH.tmp beside it, or,
/// when that name would exceed the directory's longest file name (NAME_MAX, 255 bytes on Linux
/// file systems) while PATH itself fits, a short ".wavecat-PID-N-RANDOM.tmp" in the same directory
/// (a valid 251-254-byte --out name failed with "File name too long" after all the work, e.g.
/// a 40 s calibration; session-23 probe).
std::string temporary_path(const std::string& path);

/// Writes text to temporary_path(path) and renames it over path (an existing wavecat output must be of the
/// text's own kind, output_kind_of its first line) (resolve_output: links followed, devices,
/// FIFOs and descriptors written in place, an existing file's mode and owner kept); removes the
/// temporary and throws std::runtime_error "OPTION PATH: cannot write file (...)" on any failure.
void write_file_atomically(const std::string& path, const std::string& text, const std::string& option = "");

/// Writes several files as one output: every temporary is written first, and only when all of
/// them are complete are they renamed into place, in the given order, so a write failure (disk
/// full, a directory that cannot take the temporary) leaves none of them changed (calibrate's
/// coefficients and report: a report directory that could not be written used to leave the new
/// coefficients without their report). A rename that fails after earlier ones succeeded leaves
/// those in place (so give the least important file first) and removes the other temporaries.
/// In-place targets (devices, descriptors) are written after the temporaries and before the
/// renames, so a device that fails (/dev/full) leaves no file replaced either. Each item: path,
/// text, option for errors.
struct FileToWrite {
  std::string path, text, option;
};
void write_files_atomically(const std::vector<FileToWrite>& files);

/// Moves a finished temporary (written for resolve_output(path)) into place: keeps the replaced
/// file's mode (and, as root, its owner) and renames; removes the temporary and throws on failure.
void commit_temporary(const std::string& tmp, const OutputTarget& target, const std::string& option = "");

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
/// "OPTION PATH: another process is writing this file ...". A file that cannot be opened
/// or locked (missing directory, a filesystem without locks) is left to the writer's own error:
/// the lock guards against a second writer, it is not a precondition of writing. Only regular
/// files are locked: devices (every `--out /dev/null` shares one inode) and descriptors
/// (/dev/stdout) are not. Create it after every check that can refuse the command, so a refused
/// command leaves no empty file. Released when destroyed or when the process ends (the kernel
/// drops flock locks with the descriptor).
class OutputFileLock {
 public:
  OutputFileLock(const std::string& option, const std::string& path);
  ~OutputFileLock();
  OutputFileLock(const OutputFileLock&) = delete;
  OutputFileLock& operator=(const OutputFileLock&) = delete;

 private:
  int fd_ = -1;
  std::pair<unsigned long, unsigned long> key_{0, 0};  ///< (device, inode) while locked
};

/// While alive, removes `path` if the process is ended by SIGINT, SIGTERM, SIGHUP, SIGPIPE,
/// SIGALRM, SIGUSR1, SIGUSR2 or SIGXCPU (then dies of that signal as it would have), so an
/// interrupted write leaves no temporary file behind (a killed 10,000 s simulate left a 2.4 GB
/// run.csv.tmp; SIGUSR1 and SIGALRM still left one until session 11). One path at a time; not
/// copyable.
class TempFileGuard {
 public:
  explicit TempFileGuard(const std::string& path);
  ~TempFileGuard();
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;

 private:
  bool owns_ = false;
};

/// While alive, any of those signals first writes one line to stderr,
///   HEAD <done> of <total> TAIL      (HEAD <done> TAIL when total is 0: a count, no known total)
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
  /// One more done (from any thread; counts up monotonically, unlike progress from two threads).
  static void advance();

 private:
  bool owns_ = false;
};

}  // namespace wavecat

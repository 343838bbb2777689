#include "io/files.hpp"

#include <atomic>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

namespace wavecat {

std::string toml_where(const std::string& path, const toml::source_region& r) {
  return path + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column);
}

namespace {
std::string where(const std::string& path, const std::string& option) {
  return option.empty() ? path : option + " " + path;
}
}  // namespace

void require_regular_file(const std::string& path, const std::string& option) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) {
    // Unreadable (mode 000, another user's): said so, not the parser's "PATH:0:0: File could not
    // be opened for reading".
    if (::access(path.c_str(), R_OK) != 0 && errno == EACCES)
      throw std::runtime_error(where(path, option) + ": cannot read file (" + std::strerror(errno) + ")");
    return;
  }
  if (std::filesystem::is_directory(path, ec))
    throw std::runtime_error(where(path, option) + ": is a directory, not a file");
  if (std::filesystem::exists(path, ec))  // /dev/null, a FIFO, a socket
    throw std::runtime_error(where(path, option) + ": not a regular file");
  throw std::runtime_error(where(path, option) + ": file not found");
}

toml::table parse_toml_file(const std::string& path) {
  require_regular_file(path);
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(toml_where(path, e.source()) + ": " + std::string(e.description()));
  }
}

// ---- cleanup on SIGINT / SIGTERM / SIGHUP
// One handler serves both TempFileGuard and InterruptNotice: it is installed when the first of
// them arms and the saved dispositions are put back when the last disarms, so the two may be
// alive together and end in any order (each saving and restoring "its" previous action, as
// before, could restore the other's handler as the default and loop on the signal).
namespace {
// Signals that end a process by default and that a user or a job controller sends (kill -USR1,
// timeout --signal, a shell's pipe closing): each one cleans up before the process dies of it.
constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGALRM, SIGUSR1, SIGUSR2, SIGXCPU};
constexpr int kNumCleanupSignals = static_cast<int>(sizeof kCleanupSignals / sizeof kCleanupSignals[0]);
struct sigaction g_saved[kNumCleanupSignals];
int g_users = 0;  // armed guards + notices (changed outside handlers only)

char g_temp_path[4096];
volatile std::sig_atomic_t g_temp_armed = 0;

char g_notice_head[512], g_notice_tail[1024];
std::atomic<std::size_t> g_notice_done{0};
std::size_t g_notice_total = 0;
volatile std::sig_atomic_t g_notice_armed = 0;
volatile std::sig_atomic_t g_notice_tty = 0;  // stderr a terminal (isatty is not async-signal-safe)

/// Decimal digits of n into buf (no terminator), returns the length; async-signal-safe.
std::size_t put_decimal(char* buf, std::size_t n) {
  char rev[24];
  std::size_t k = 0;
  do { rev[k++] = static_cast<char>('0' + n % 10); n /= 10; } while (n && k < sizeof rev);
  for (std::size_t i = 0; i < k; ++i) buf[i] = rev[k - 1 - i];
  return k;
}

extern "C" void cleanup_and_die(int sig) {
  if (g_temp_armed) ::unlink(g_temp_path);  // async-signal-safe
  if (g_notice_armed) {
    char line[2048];
    std::size_t n = 0;
    auto put = [&](const char* s) { while (*s && n < sizeof line - 32) line[n++] = *s++; };
    if (g_notice_tty) put("\n");  // off a progress bar's line (drawn on a terminal only)
    put(g_notice_head);
    n += put_decimal(line + n, g_notice_done.load(std::memory_order_relaxed));
    if (g_notice_total > 0) {  // 0: a count without a known total
      put(" of ");
      n += put_decimal(line + n, g_notice_total);
    }
    put(g_notice_tail);
    put("\n");
    [[maybe_unused]] const ssize_t w = ::write(2, line, n);  // async-signal-safe
  }
  // Then whatever the signal did before (normally: end the process).
  for (int i = 0; i < kNumCleanupSignals; ++i)
    if (kCleanupSignals[i] == sig) sigaction(sig, &g_saved[i], nullptr);
  std::raise(sig);
}

/// First user: save the dispositions and install the handler; an ignored signal stays ignored
/// (nohup, background jobs of a script): the run goes on.
void acquire_handler() {
  if (g_users++ > 0) return;
  struct sigaction sa {};
  sa.sa_handler = cleanup_and_die;
  sigemptyset(&sa.sa_mask);
  for (int i = 0; i < kNumCleanupSignals; ++i) {
    sigaction(kCleanupSignals[i], nullptr, &g_saved[i]);
    if (g_saved[i].sa_handler != SIG_IGN) sigaction(kCleanupSignals[i], &sa, nullptr);
  }
}

/// Last user gone: the saved dispositions back.
void release_handler() {
  if (--g_users > 0) return;
  for (int i = 0; i < kNumCleanupSignals; ++i) sigaction(kCleanupSignals[i], &g_saved[i], nullptr);
}
}  // namespace

TempFileGuard::TempFileGuard(const std::string& path) {
  if (g_temp_armed || path.size() >= sizeof g_temp_path) return;  // one at a time
  std::memcpy(g_temp_path, path.c_str(), path.size() + 1);
  g_temp_armed = 1;
  owns_ = true;
  acquire_handler();
}

TempFileGuard::~TempFileGuard() {
  if (!owns_) return;
  g_temp_armed = 0;
  release_handler();
}

InterruptNotice::InterruptNotice(const std::string& head, std::size_t total, const std::string& tail) {
  if (g_notice_armed || head.size() >= sizeof g_notice_head || tail.size() >= sizeof g_notice_tail) return;
  std::memcpy(g_notice_head, head.c_str(), head.size() + 1);
  std::memcpy(g_notice_tail, tail.c_str(), tail.size() + 1);
  g_notice_total = total;
  g_notice_tty = ::isatty(2) ? 1 : 0;
  g_notice_done.store(0);
  g_notice_armed = 1;
  owns_ = true;
  acquire_handler();
}

InterruptNotice::~InterruptNotice() {
  if (!owns_) return;
  g_notice_armed = 0;
  release_handler();
}

void InterruptNotice::progress(std::size_t done) { g_notice_done.store(done, std::memory_order_relaxed); }
void InterruptNotice::advance() { g_notice_done.fetch_add(1, std::memory_order_relaxed); }

namespace {

/// The descriptor of this process that `p` names (/dev/stdin, /dev/stdout, /dev/stderr,
/// /dev/fd/N, /proc/self/fd/N, /proc/<our pid>/fd/N), or -1.
int descriptor_named(const std::string& p) {
  if (p == "/dev/stdin") return 0;
  if (p == "/dev/stdout") return 1;
  if (p == "/dev/stderr") return 2;
  for (const std::string& prefix : {std::string("/dev/fd/"), std::string("/proc/self/fd/"),
                                    "/proc/" + std::to_string(::getpid()) + "/fd/"}) {
    if (p.size() <= prefix.size() || p.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string n = p.substr(prefix.size());
    if (n.size() > 6 || n.find_first_not_of("0123456789") != std::string::npos) return -1;
    return std::stoi(n);
  }
  return -1;
}

/// Follows `path` through symbolic links one hop at a time (at most 40, like the kernel) and
/// stops early at a descriptor name; `fd` receives that descriptor, else -1.
std::string follow_links(const std::string& path, int& fd) {
  namespace fs = std::filesystem;
  fs::path cur = path;
  fd = -1;
  for (int hop = 0; hop < 40; ++hop) {
    if ((fd = descriptor_named(cur.lexically_normal().string())) >= 0) return cur.string();
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(cur, ec))) break;
    const fs::path next = fs::read_symlink(cur, ec);
    if (ec) break;
    cur = next.is_absolute() ? next : (cur.parent_path() / next);
  }
  return cur.lexically_normal().string();
}

}  // namespace

namespace {
/// (device, inode) of the files this process holds an OutputFileLock on: its own final write of
/// such a file (a sweep's sort at the end) must not take the lock for another process's.
std::mutex g_locked_mutex;
std::set<std::pair<unsigned long, unsigned long>> g_locked;

std::pair<unsigned long, unsigned long> inode_key(const struct stat& st) {
  return {static_cast<unsigned long>(st.st_dev), static_cast<unsigned long>(st.st_ino)};
}

/// The refusal when another process holds the lock on an output.
std::runtime_error locked_elsewhere(const std::string& shown) {
  return std::runtime_error(shown + ": another process is writing this file (it holds a lock on it: a running wavecat "
                                    "sweep or optimise?); wait for it to finish or choose another file");
}
}  // namespace

OutputFileLock::OutputFileLock(const std::string& option, const std::string& path) {
  int named_fd = -1;
  follow_links(path, named_fd);
  if (named_fd >= 0) return;  // a descriptor (/dev/stdout): nothing to share, nothing to lock
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) return;  // the writer reports why it cannot write
  // Only regular files: every `--out /dev/null` shares one inode, and two unrelated runs
  // discarding their rows must not stop each other.
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    return;
  }
  // Retried for ~0.1 s: another command's probe (resolve_output) holds a shared lock for an
  // instant, and must not make a starting sweep refuse its file.
  bool locked = false;
  for (int attempt = 0; attempt < 20 && !locked; ++attempt) {
    locked = ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
    if (!locked && errno != EWOULDBLOCK) break;
    if (!locked) ::usleep(5000);
  }
  if (locked) {
    std::lock_guard<std::mutex> g(g_locked_mutex);
    key_ = inode_key(st);
    g_locked.insert(key_);
    return;
  }
  const int err = errno;
  ::close(fd_);
  fd_ = -1;
  if (err == EWOULDBLOCK) throw locked_elsewhere(where(path, option));
}

OutputFileLock::~OutputFileLock() {
  if (fd_ < 0) return;
  {
    std::lock_guard<std::mutex> g(g_locked_mutex);
    g_locked.erase(key_);
  }
  ::close(fd_);  // closing drops the lock
}

namespace {

std::mutex g_permitted_mutex;
std::vector<std::string> g_permitted;  ///< paths permit_replacing() named

bool replacing_permitted(const std::string& path) {
  std::lock_guard<std::mutex> g(g_permitted_mutex);
  for (const std::string& p : g_permitted)
    if (same_file(p, path)) return true;
  return false;
}

/// Whether the first line of an existing file is that of a file wavecat writes: every CSV and
/// TOML output starts "# wavecat COMMAND:", the calibration's coefficients "# Model coefficients
/// fitted by `wavecat calibrate`" and its report "# Calibration report". An empty file counts
/// (a lock or an interrupted command leaves one).
bool written_by_wavecat(const std::string& path, std::string& first_line) {
  std::ifstream f(path, std::ios::binary);
  std::getline(f, first_line);
  if (first_line.size() > 60) first_line = first_line.substr(0, 57) + "...";
  if (first_line.empty() && f.peek() == std::char_traits<char>::eof()) return true;
  for (const char* sig : {"# wavecat ", "# Model coefficients fitted by `wavecat calibrate`", "# Calibration report"})
    if (first_line.rfind(sig, 0) == 0) return true;
  return false;
}

/// Throws when another process holds an OutputFileLock on the existing file `path` (a sweep
/// writing its rows): replacing it would lose them.
void require_not_locked_elsewhere(const std::string& path, const std::string& shown) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  struct stat st {};
  bool ours = false;
  if (::fstat(fd, &st) == 0) {
    std::lock_guard<std::mutex> g(g_locked_mutex);
    ours = g_locked.count(inode_key(st)) > 0;
  }
  // A shared lock: it conflicts with a writer's exclusive one and not with another probe. (While
  // it is held, a writer starting that instant waits: OutputFileLock retries briefly.)
  const bool busy = !ours && ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // drops the probe's lock
  if (busy) throw locked_elsewhere(shown);
}

/// Throws "WHERE: cannot write file (directory DIR: reason)" when this user may not create files
/// in the directory of `path` (the temporary and the rename need it): checked before the work,
/// not after a 30 s calibration.
void require_writable_directory(const std::string& path, const std::string& shown) {
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (::access(dir.c_str(), W_OK | X_OK) != 0 && (errno == EACCES || errno == EROFS || errno == EPERM))
    throw std::runtime_error(shown + ": cannot write file (directory " + dir.string() + ": " + std::strerror(errno) + ")");
  // access() says yes to root everywhere, also in /proc or /sys, where no file can be created:
  // `calibrate --out /proc/x.toml` fitted for 20 s and failed at the end. So a file is created
  // there, as the temporary will be: an unnamed one (O_TMPFILE, gone when closed, so nothing is
  // left even where files cannot be removed, e.g. an append-only directory), or, on a file
  // system without O_TMPFILE (/proc and /sys say so too), a named one removed at once.
  const auto refuse = [&](int err) {
    throw std::runtime_error(shown + ": cannot write file (cannot create a file in " + dir.string() + ": " +
                             std::strerror(err) + ")");
  };
  int fd = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0600);
  if (fd >= 0) {
    ::close(fd);
    return;
  }
  if (errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL) refuse(errno);
  std::string probe = (dir / ".wavecat-probe-XXXXXX").string();
  fd = ::mkstemp(probe.data());
  if (fd < 0) refuse(errno);
  ::close(fd);
  ::unlink(probe.c_str());  // (cannot fail where files can be created, short of an append-only directory)
}

}  // namespace

void permit_replacing(const std::string& path) {
  std::lock_guard<std::mutex> g(g_permitted_mutex);
  g_permitted.push_back(path);
}

OutputKind output_kind_of(const std::string& first_line) {
  if (first_line.rfind("# Model coefficients fitted by `wavecat calibrate`", 0) == 0) return OutputKind::Coefficients;
  if (first_line.rfind("# Calibration report", 0) == 0) return OutputKind::Report;
  if (first_line.rfind("# wavecat optimise: best design", 0) == 0) return OutputKind::Vessel;
  if (first_line.rfind("# wavecat optimise:", 0) == 0) return OutputKind::History;
  if (first_line.rfind("# wavecat simulate:", 0) == 0) return OutputKind::Simulate;
  if (first_line.rfind("# wavecat sweep summary:", 0) == 0) return OutputKind::SweepSummary;
  if (first_line.rfind("# wavecat sweep:", 0) == 0) return OutputKind::Sweep;
  if (first_line.rfind("# wavecat balance:", 0) == 0) return OutputKind::Balance;
  if (first_line.rfind("# wavecat ", 0) == 0) return OutputKind::Table;
  return OutputKind::Any;
}

const char* output_kind_name(OutputKind k) {
  switch (k) {
    case OutputKind::Table: return "table (CSV)";
    case OutputKind::Vessel: return "vessel file (optimise --out-vessel)";
    case OutputKind::Coefficients: return "coefficients file (calibrate)";
    case OutputKind::Report: return "calibration report";
    case OutputKind::Simulate: return "time history (simulate)";
    case OutputKind::Sweep: return "sweep table (sweep --out)";
    case OutputKind::SweepSummary: return "sweep summary (sweep --summary)";
    case OutputKind::Balance: return "force balance (balance --out)";
    case OutputKind::History: return "convergence history (optimise --history)";
    case OutputKind::Any: break;
  }
  return "file";
}

namespace {
std::string first_line_of(const std::string& text) { return text.substr(0, text.find('\n')); }
}  // namespace

OutputTarget resolve_output(const std::string& path, const std::string& option, bool only_wavecat_outputs,
                            OutputKind kind) {
  OutputTarget t;
  t.path = follow_links(path, t.fd);
  if (t.fd >= 0) {
    t.in_place = true;
    return t;
  }
  struct stat st {};
  if (::stat(t.path.c_str(), &st) != 0) {  // a new file: only its directory must be there
    if (errno == ENAMETOOLONG)  // refused now, not after the work (temporary_path; review)
      throw std::runtime_error(where(path, option) + ": cannot write file (File name too long)");
    require_output_directory(t.path, option);
    require_writable_directory(t.path, where(path, option));
    return t;
  }
  if (S_ISDIR(st.st_mode))
    throw std::runtime_error(where(path, option) + ": is a directory; give a file name");
  if (!S_ISREG(st.st_mode)) {
    t.in_place = true;
    return t;
  }
  if (::access(t.path.c_str(), W_OK) != 0)
    throw std::runtime_error(where(path, option) + ": cannot write file (" + std::strerror(errno) + ")");
  // A file another process is writing is named as such first, whatever its kind (a running
  // sweep's file given to simulate; with each command's CSV its own kind since session 23, the
  // kind check below would otherwise answer first).
  require_not_locked_elsewhere(t.path, where(path, option));
  // Only wavecat's own outputs are replaced: `--out data/reference/cfd_velocity.csv`, a vessel
  // file, the calibration declaration, a source file or the program itself were overwritten
  // without a word (session-13 audit).
  std::string first;
  if (only_wavecat_outputs && !replacing_permitted(t.path) && !written_by_wavecat(t.path, first)) {
    // Quoted as the user would see it in an editor: a binary's "first line" holds NUL bytes,
    // which cut the exception's message short (the advice after it was lost), so control bytes
    // are shown as '?' and a long line is cut at 60 bytes.
    std::string shown;
    for (char c : first.substr(0, 60)) {
      const unsigned char u = static_cast<unsigned char>(c);
      shown += u < 0x20 || u == 0x7F ? '?' : c;
    }
    if (first.size() > 60) shown += "...";
    throw std::runtime_error(where(path, option) + ": exists and is not a wavecat output (its first line is \"" + shown +
                             "\"); wavecat replaces only files it wrote: remove it or choose another name");
  }
  if (only_wavecat_outputs && kind != OutputKind::Any && !replacing_permitted(t.path)) {
    const OutputKind there = output_kind_of(first);
    if (there != OutputKind::Any && there != kind)
      throw std::runtime_error(where(path, option) + ": exists and is a wavecat " + output_kind_name(there) +
                               ", and this writes a " + output_kind_name(kind) +
                               ": remove it or choose another name");
  }
  require_writable_directory(t.path, where(path, option));
  t.exists = true;
  t.mode = st.st_mode & 0777;  // not setuid/setgid bits onto a file someone else may own now
  t.uid = st.st_uid;
  t.gid = st.st_gid;
  return t;
}

namespace {
/// A C stream on a dup of descriptor `fd` ("w" on fdopen does not truncate), or nullptr.
std::FILE* stream_on_descriptor(int fd) {
  const int d = ::dup(fd);
  if (d < 0) return nullptr;
  std::FILE* f = ::fdopen(d, "wb");
  if (!f) ::close(d);
  return f;
}
}  // namespace

std::FILE* open_in_place(const OutputTarget& target) {
  return target.fd >= 0 ? stream_on_descriptor(target.fd) : std::fopen(target.path.c_str(), "wb");
}

std::FILE* open_output_file(const std::string& path, bool append) {
  int fd = -1;
  follow_links(path, fd);
  return fd >= 0 ? stream_on_descriptor(fd) : std::fopen(path.c_str(), append ? "ab" : "wb");
}

std::string temporary_path(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string name = p.filename().string();
  const std::filesystem::path dir = p.parent_path().empty() ? std::filesystem::path(".") : p.parent_path();
  long name_max = ::pathconf(dir.c_str(), _PC_NAME_MAX);
  if (name_max <= 0) name_max = 255;
  if (name.size() + 4 <= static_cast<std::size_t>(name_max)) return path + ".tmp";
  // PID, a per-process counter and 64 random bits: two processes with the same PID (containers
  // sharing the directory) do not pick the same name (review). No file is made here (mkstemp
  // would leave one behind when the caller fails before writing it).
  static std::atomic<unsigned> counter{0};
  static const unsigned long long salt = [] {
    std::random_device rd;
    return (static_cast<unsigned long long>(rd()) << 32) ^ rd();
  }();
  char tag[64];
  std::snprintf(tag, sizeof tag, ".wavecat-%ld-%u-%016llx.tmp", static_cast<long>(::getpid()), counter++, salt);
  return (p.parent_path() / tag).string();
}

void commit_temporary(const std::string& tmp, const OutputTarget& target, const std::string& option) {
  // Checked again at the end of the work: a sweep may have started writing the file since
  // (simulate's 20,000 s run renamed over a sweep that had begun meanwhile; session-13 review).
  try {
    require_not_locked_elsewhere(target.path, where(target.path, option));
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (target.exists) {  // best effort: the content matters more
    ::chmod(tmp.c_str(), target.mode);
    if (::geteuid() == 0 && ::chown(tmp.c_str(), target.uid, target.gid) != 0) {
      // root replacing another user's file: it stays theirs if it can; else root's
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target.path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(where(target.path, option) + ": cannot write file (" + ec.message() + ")");
  }
}

namespace {

/// Writes `text` to the new file `tmp`; on failure removes it and throws "WHERE: cannot write
/// file (reason)".
void write_temporary(const std::string& tmp, const std::string& text, const std::string& what) {
  errno = 0;
  std::ofstream f(tmp, std::ios::binary);
  f << text;
  f.flush();
  if (!f) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error(what + ": cannot write file" +
                             (err ? std::string(" (") + std::strerror(err) + ")" : std::string()));
  }
}

/// Writes `text` into an in-place target (device, FIFO, descriptor).
void write_in_place(const OutputTarget& target, const std::string& text, const std::string& what) {
  errno = 0;
  std::FILE* f = open_in_place(target);
  bool ok = f && std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (f && std::fclose(f) != 0) ok = false;  // a full device fails here, at the flush
  const int err = errno;
  if (!ok) throw std::runtime_error(what + ": cannot write file (" + std::strerror(err ? err : EIO) + ")");
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& text, const std::string& option) {
  const OutputTarget target = resolve_output(path, option, true, output_kind_of(first_line_of(text)));
  if (target.in_place) return write_in_place(target, text, where(path, option));
  const std::string tmp = temporary_path(target.path);
  const TempFileGuard guard(tmp);
  write_temporary(tmp, text, where(path, option));
  commit_temporary(tmp, target, option);
}

void write_files_atomically(const std::vector<FileToWrite>& files) {
  std::vector<OutputTarget> targets;
  for (const FileToWrite& f : files)
    targets.push_back(resolve_output(f.path, f.option, true, output_kind_of(first_line_of(f.text))));
  std::vector<std::string> temps(files.size());  // empty for in-place targets
  auto remove_temps = [&](std::size_t from) {
    for (std::size_t i = from; i < temps.size(); ++i)
      if (!temps[i].empty()) std::remove(temps[i].c_str());
  };
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (targets[i].in_place) continue;
    temps[i] = temporary_path(targets[i].path);
    try {
      write_temporary(temps[i], files[i].text, where(files[i].path, files[i].option));
    } catch (...) {
      remove_temps(0);
      throw;
    }
  }
  // Devices, FIFOs and descriptors (/dev/null, /dev/stdout) have no temporary: written before
  // any rename, so one that fails (/dev/full) leaves every file as it was (calibrate left its
  // renamed report beside an unwritten --out /dev/full; session-21 review).
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (!targets[i].in_place) continue;
    try {
      write_in_place(targets[i], files[i].text, where(files[i].path, files[i].option));
    } catch (...) {
      remove_temps(0);
      throw;
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (temps[i].empty()) continue;
    try {
      commit_temporary(temps[i], targets[i], files[i].option);  // removes its own on failure
    } catch (...) {
      remove_temps(i + 1);
      throw;
    }
  }
}

void require_output_directory(const std::string& path, const std::string& option) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (dir.empty() || std::filesystem::is_directory(dir, ec)) return;
  const bool exists = std::filesystem::exists(dir, ec);
  if (ec) return;  // cannot tell: leave the diagnosis to the write itself
  throw std::runtime_error(where(path, option) + ": cannot write file (" +
                           (exists ? dir.string() + " is not a directory)"
                                   : "directory " + dir.string() + " does not exist)"));
}

bool same_file(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code ec1, ec2;
  if (fs::exists(a, ec1) && fs::exists(b, ec2)) {
    std::error_code ec;
    const bool eq = fs::equivalent(a, b, ec);
    return !ec && eq;
  }
  const fs::path pa = fs::weakly_canonical(fs::absolute(a, ec1), ec1);
  const fs::path pb = fs::weakly_canonical(fs::absolute(b, ec2), ec2);
  return !ec1 && !ec2 && pa == pb;
}

}  // namespace wavecat

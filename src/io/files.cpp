#include "io/files.hpp"

#include <atomic>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <stdexcept>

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
  if (std::filesystem::is_regular_file(path, ec)) return;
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
    if (::isatty(2)) put("\n");  // off a progress bar's line (drawn on a terminal only)
    put(g_notice_head);
    n += put_decimal(line + n, g_notice_done.load(std::memory_order_relaxed));
    put(" of ");
    n += put_decimal(line + n, g_notice_total);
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

OutputFileLock::OutputFileLock(const std::string& option, const std::string& path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) return;  // the writer reports why it cannot write
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
  const int err = errno;
  ::close(fd_);
  fd_ = -1;
  if (err == EWOULDBLOCK)
    throw std::runtime_error(where(path, option) +
                             ": another wavecat process is writing this file (it holds its lock); wait for it to "
                             "finish or choose another file");
}

OutputFileLock::~OutputFileLock() {
  if (fd_ >= 0) ::close(fd_);  // closing drops the lock
}

OutputTarget resolve_output(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
  OutputTarget t;
  t.path = path;
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(path, ec)) && fs::exists(path, ec)) {
    const fs::path target = fs::canonical(path, ec);
    if (!ec) t.path = target.string();
  }
  struct stat st {};
  if (::stat(t.path.c_str(), &st) != 0) {  // a new file: only its directory must be there
    require_output_directory(t.path, option);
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
  t.exists = true;
  t.mode = st.st_mode & 07777;
  return t;
}

void commit_temporary(const std::string& tmp, const OutputTarget& target, const std::string& option) {
  if (target.exists) ::chmod(tmp.c_str(), target.mode);  // best effort: the content matters more
  std::error_code ec;
  std::filesystem::rename(tmp, target.path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(where(target.path, option) + ": cannot write file (" + ec.message() + ")");
  }
}

void write_file_atomically(const std::string& path, const std::string& text, const std::string& option) {
  const OutputTarget target = resolve_output(path, option);
  if (target.in_place) {
    errno = 0;
    std::FILE* f = std::fopen(target.path.c_str(), "wb");
    bool ok = f && std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (f && std::fclose(f) != 0) ok = false;  // a full device fails here, at the flush
    const int err = errno;
    if (!ok)
      throw std::runtime_error(where(path, option) + ": cannot write file (" + std::strerror(err ? err : EIO) + ")");
    return;
  }
  const std::string tmp = target.path + ".tmp";
  const TempFileGuard guard(tmp);
  {
    std::ofstream f(tmp, std::ios::binary);
    f << text;
    f.flush();
    if (!f) {
      const int err = errno;
      std::remove(tmp.c_str());
      throw std::runtime_error(where(path, option) + ": cannot write file" +
                               (err ? std::string(" (") + std::strerror(err) + ")" : std::string()));
    }
  }
  commit_temporary(tmp, target, option);
}

void write_files_atomically(const std::vector<FileToWrite>& files) {
  std::vector<OutputTarget> targets;
  for (const FileToWrite& f : files) targets.push_back(resolve_output(f.path, f.option));
  std::vector<std::string> temps;
  auto remove_temps = [&] {
    for (const std::string& t : temps) std::remove(t.c_str());
  };
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (targets[i].in_place) continue;
    const std::string tmp = targets[i].path + ".tmp";
    temps.push_back(tmp);
    std::ofstream out(tmp, std::ios::binary);
    out << files[i].text;
    out.flush();
    if (!out) {
      remove_temps();
      throw std::runtime_error(where(files[i].path, files[i].option) + ": cannot write file");
    }
  }
  std::size_t k = 0;
  for (std::size_t i = 0; i < files.size(); ++i)
    if (!targets[i].in_place) commit_temporary(temps[k++], targets[i], files[i].option);
  // Devices and FIFOs (/dev/null) have no temporary: written last, in place.
  for (std::size_t i = 0; i < files.size(); ++i)
    if (targets[i].in_place) write_file_atomically(files[i].path, files[i].text, files[i].option);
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

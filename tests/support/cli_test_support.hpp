#pragma once
// Helpers shared by the tests that run the `wavecat` binary (WAVECAT_BINARY) as a user would:
// a scratch directory per test, running a command there with stdout/stderr captured, and small
// text utilities. Header-only; each test file includes it inside its own anonymous namespace use.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace wavecat_test {

namespace fs = std::filesystem;

struct CliRun {
  int rc = -1;  ///< exit status, -1 if the process did not exit normally
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// A fresh scratch directory for the running test (ctest runs tests in parallel processes).
inline fs::path scratch(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::temp_directory_path() /
                     (prefix + "_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Runs `wavecat ARGS` in `dir` (ARGS may start with the program name "wavecat").
inline CliRun run_wavecat(std::string args, const fs::path& dir) {
  if (args.rfind("wavecat ", 0) == 0) args = args.substr(8);
  const fs::path o = dir / "stdout.txt", e = dir / "stderr.txt";
  const std::string cmd = "cd '" + dir.string() + "' && '" WAVECAT_BINARY "' " + args + " >'" +
                          o.string() + "' 2>'" + e.string() + "'";
  const int st = std::system(cmd.c_str());
  CliRun r;
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

/// Shell single-quoting of one argument.
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string read_file(const std::string& path) { return slurp(path); }

/// For tests that signal a running command: runs the shell command `start` in the background
/// (its pid in $pid), polls the shell condition `ready` every 0.05 s for up to `seconds`, then
/// runs `then` (which signals $pid and sets the exit status). If `ready` never holds, the process
/// is killed and the status is 2 (nothing was checked). Polling instead of sleeping keeps a slow
/// machine from signalling before the command has got there. Returns std::system's status.
inline int signal_when_ready(const std::string& start, const std::string& ready, const std::string& then,
                             double seconds = 30.0) {
  const int polls = static_cast<int>(seconds / 0.05);
  const std::string script = start + " & pid=$!; i=0; while ! { " + ready + "; } && [ $i -lt " +
                             std::to_string(polls) + " ]; do sleep 0.05; i=$((i+1)); done; { " + ready +
                             "; } || { kill -KILL $pid; exit 2; }; " + then;
  return std::system(("sh -c " + quote(script)).c_str());
}

/// Runs `wavecat ARGS` in the current directory: stdout through a pipe, stderr through the
/// file `err_file` (removed afterwards).
inline CliRun run_wavecat_here(const std::string& args, const std::string& err_file) {
  const std::string cmd = quote(WAVECAT_BINARY) + " " + args + " 2>" + quote(err_file);
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = slurp(err_file);
  std::remove(err_file.c_str());
  return r;
}

inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> v;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      v.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  v.push_back(cur);
  return v;
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

}  // namespace wavecat_test

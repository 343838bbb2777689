// wavecat command-line interface. All physics lives in wavecat_core; this file parses arguments,
// reports errors on one line and formats results.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

#include "app/commands.hpp"

int main(int argc, char** argv) {
  // Started with stdin, stdout or stderr closed (`2>&-`), the first file the program opens would
  // take that descriptor, and a message meant for stderr would land in an output file: hold the
  // three open instead. stdin and stderr on /dev/null; stdout on /dev/full, so that a command
  // whose result goes to stdout fails as for any other failed write ("cannot write to standard
  // output", exit 1) instead of succeeding with its result thrown away (as `ls >&-` fails).
  for (int fd = 0; fd <= 2; ++fd)
    if (::fcntl(fd, F_GETFD) == -1) {
      const int n = ::open(fd == 1 ? "/dev/full" : "/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
      if (n >= 0 && n != fd) {
        ::dup2(n, fd);
        ::close(n);
      }
    }
  return wavecat::app::run_cli(argc, argv);
}

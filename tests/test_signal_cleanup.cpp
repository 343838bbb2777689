// io/files.hpp: TempFileGuard and InterruptNotice share one SIGINT/SIGTERM/SIGHUP handler. They
// may be alive together and end in any order; when the last ends, the dispositions in force
// before the first are back. Reference: the session-9 code review, which found that each saving
// and restoring "its" previous action left the handler installed as the "default" when they
// ended out of order, so a later SIGTERM looped on the handler instead of ending the process.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <stdexcept>

#include "io/files.hpp"

namespace {

void (*disposition(int sig))(int) {
  struct sigaction sa {};
  sigaction(sig, nullptr, &sa);
  return sa.sa_handler;
}

}  // namespace

TEST(SignalCleanup, DispositionsComeBackWhateverOrderTheGuardsEnd) {
  std::signal(SIGTERM, SIG_DFL);
  std::signal(SIGHUP, SIG_IGN);  // as under nohup: must stay ignored throughout
  {
    auto* guard = new wavecat::TempFileGuard("/tmp/wavecat_signal_test.tmp");
    auto* notice = new wavecat::InterruptNotice("interrupted after ", 10, " cases");
    EXPECT_NE(disposition(SIGTERM), SIG_DFL);
    EXPECT_EQ(disposition(SIGHUP), SIG_IGN);
    delete guard;  // the first one ends first: the notice's handler must stay in force
    EXPECT_NE(disposition(SIGTERM), SIG_DFL);
    delete notice;
  }
  EXPECT_EQ(disposition(SIGTERM), SIG_DFL);
  EXPECT_EQ(disposition(SIGHUP), SIG_IGN);
  // And again, now that both have ended, in the other order: the defaults come back again.
  {
    auto* notice = new wavecat::InterruptNotice("interrupted after ", 10, " cases");
    auto* guard = new wavecat::TempFileGuard("/tmp/wavecat_signal_test.tmp");
    delete notice;
    EXPECT_NE(disposition(SIGTERM), SIG_DFL);
    delete guard;
  }
  EXPECT_EQ(disposition(SIGTERM), SIG_DFL);
  std::signal(SIGHUP, SIG_DFL);
}

// Reference: the session-21 review. calibrate writes its report and its coefficients as one
// output (write_files_atomically); with `--out /dev/full` the report was renamed into place and
// then the device failed, leaving a new report beside the old coefficients. A device (written in
// place, no temporary) is now written before any rename, so its failure leaves every file as it
// was.
TEST(AtomicWrites, AFailingDeviceLeavesTheOtherFilesUnwritten) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::filesystem::path d = std::filesystem::temp_directory_path() / "wavecat_atomic_dev_full";
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  const std::string report = (d / "R.md").string();
  EXPECT_THROW(wavecat::write_files_atomically({{report, "# Calibration report\nnew\n", "--report"},
                                                {"/dev/full", "# Model coefficients fitted by `wavecat calibrate`\n", "--out"}}),
               std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(report));
  EXPECT_FALSE(std::filesystem::exists(report + ".tmp"));
  // With a device that works the regular file is written as well.
  wavecat::write_files_atomically({{report, "# Calibration report\nnew\n", "--report"},
                                   {"/dev/null", "# Model coefficients fitted by `wavecat calibrate`\n", "--out"}});
  EXPECT_TRUE(std::filesystem::exists(report));
  std::filesystem::remove_all(d);
}

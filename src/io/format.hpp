#pragma once
// Number formatting for messages and file headers, shared by the library and the CLI.
#include <string>

namespace wavecat {

/// printf's %.<digits>g: "0.15", "12", "1e-09"; digits = 17 round-trips a double.
std::string format_g(double x, int digits = 10);

}  // namespace wavecat

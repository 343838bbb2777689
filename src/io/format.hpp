#pragma once
// Number formatting for messages and file headers, shared by the library and the CLI.
#include <string>
#include <string_view>

namespace wavecat {

/// printf's %.<digits>g: "0.15", "12", "1e-09"; digits = 17 round-trips a double.
std::string format_g(double x, int digits = 10);

/// The shortest of %.15g, %.16g, %.17g that reads back (strtod) to exactly x: "0.1", not
/// "0.10000000000000001", and still every bit of x. For values written to files that are read
/// again (sweep CSVs, vessel files).
std::string format_shortest(double x);

/// Input text quoted in an error message, cut to its first 60 bytes ("..." added): a 50 MB
/// field of a sea-states file made a 50 MB "one-line" error (session-23 probe).
std::string excerpt(std::string_view text);

}  // namespace wavecat

// Text a client chose (its Hello's client name, an error message quoting a request) as it
// may appear in the server's log: one line, printable, and short. A newline in it would
// forge a log line of its own, a terminal escape would rewrite an operator's screen, and a
// megabyte would make a megabyte line.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace flocke::server {

inline constexpr std::size_t kLogTextBytes = 200;

// Printable ASCII and well-formed UTF-8 pass; backslash, control characters and any other
// byte become \\, \n, \r, \t or \xNN. Past `max_bytes` of input the rest is cut and
// "... (N bytes)" says how long it was.
std::string log_text(std::string_view text, std::size_t max_bytes = kLogTextBytes);

}  // namespace flocke::server

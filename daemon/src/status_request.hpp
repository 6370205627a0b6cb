// The status protocol's requests as bytes (daemon/PROTOCOL.md, "Framing"):
// where one ends in a client's input and what it names. Pure functions, so
// they are fuzzed on their own (tests/status/fuzz). Internal to the status
// server.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace rapport::daemon {

// A request longer than this without a terminator is an error and discarded.
inline constexpr std::size_t kMaxRequestBytes = 4096;

// Finds requests in a client's unparsed input: each ends at ';' or a
// newline outside a JSON string (a newline ends one even inside a string,
// so a stray quote cannot swallow the session). Keeps the one bit of state
// that spans reads: skipping the rest of an over-long request.
class RequestScanner {
 public:
  enum class Step {
    Request,   // `request` is the next one, trimmed (maybe empty: skip it)
    TooLong,   // more than kMaxRequestBytes: answer ERROR; the rest up to its terminator is skipped
    NeedMore,  // no complete request left from `start`
  };
  // Scans `in` from `start`, which it advances past what it consumed.
  Step next(std::string_view in, std::size_t& start, std::string_view& request);

 private:
  bool discarding_ = false;
};

// "?NAME;" or "?NAME=JSON;" taken apart: NAME is upper-case letters, digits
// and '_'; args is what follows '=', trimmed ("" when there is none).
struct Request {
  std::string_view name;
  std::string_view args;
};
// False, with the ERROR message, when `req` is not of that shape.
bool parse_request(std::string_view req, Request& out, std::string& error);

std::string_view trim(std::string_view s);
// The offending request as error messages quote it, shortened.
std::string quote(std::string_view req);

}  // namespace rapport::daemon

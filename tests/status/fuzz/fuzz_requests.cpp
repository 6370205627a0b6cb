// libFuzzer target: the status socket's request parser, on what a client
// sends. Built by run_fuzz.sh with clang++-14 -fsanitize=fuzzer,address,
// undefined. Beyond "no crash, no UB":
//   - every request found is at most kMaxRequestBytes, trimmed, and lies in
//     the input;
//   - where no request was too long, the same requests are found whatever
//     the input's split into reads (the server scans what each read adds);
//   - a request that parses has a NAME of A-Z, 0-9 and '_', and its JSON
//     arguments parse or are rejected without harm.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "../../../daemon/src/status_request.hpp"

namespace {

using rapport::daemon::kMaxRequestBytes;
using rapport::daemon::RequestScanner;

void require(bool ok) {
  if (!ok) __builtin_trap();
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

struct Scan {
  std::vector<std::string> requests;
  int too_long = 0;
};

// As the server does: append a read, take every complete request, keep the rest.
Scan scan(std::string_view data, std::size_t chunk) {
  Scan out;
  RequestScanner scanner;
  std::string in;
  for (std::size_t off = 0; off < data.size(); off += chunk) {
    in.append(data.substr(off, chunk));
    std::size_t start = 0;
    std::string_view req;
    for (;;) {
      const RequestScanner::Step step = scanner.next(in, start, req);
      require(start <= in.size());
      if (step == RequestScanner::Step::NeedMore) break;
      if (step == RequestScanner::Step::TooLong) {
        ++out.too_long;
        continue;
      }
      require(req.size() <= kMaxRequestBytes);
      require(req.data() >= in.data() && req.data() + req.size() <= in.data() + in.size());
      if (!req.empty()) require(!is_space(req.front()) && !is_space(req.back()));
      if (!req.empty()) out.requests.emplace_back(req);
    }
    in.erase(0, start);
  }
  return out;
}

void check_parse(const std::string& req) {
  rapport::daemon::Request r;
  std::string error;
  if (!rapport::daemon::parse_request(req, r, error)) {
    require(!error.empty() && error.size() < 200);
    return;
  }
  for (const char c : r.name) require((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_');
  if (!r.args.empty()) {
    const auto j = nlohmann::json::parse(r.args, nullptr, false);
    if (!j.is_discarded()) (void)j.dump();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 64;
  const std::string_view input(reinterpret_cast<const char*>(data) + 1, size - 1);
  const Scan whole = scan(input, input.size() + 1);
  const Scan split = scan(input, chunk);
  if (whole.too_long == 0 && split.too_long == 0) require(whole.requests == split.requests);
  for (const std::string& r : whole.requests) check_parse(r);
  return 0;
}

#include "status_request.hpp"

namespace rapport::daemon {

std::string_view trim(std::string_view s) {
  const auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && ws(s.front())) s.remove_prefix(1);
  while (!s.empty() && ws(s.back())) s.remove_suffix(1);
  return s;
}

std::string quote(std::string_view req) {
  constexpr std::size_t kMax = 64;
  return req.size() <= kMax ? std::string(req) : std::string(req.substr(0, kMax)) + "...";
}

RequestScanner::Step RequestScanner::next(std::string_view in, std::size_t& start, std::string_view& request) {
  for (;;) {
    if (discarding_) {
      const auto end = in.find_first_of(";\n", start);
      if (end == std::string_view::npos) {
        start = in.size();
        return Step::NeedMore;
      }
      start = end + 1;
      discarding_ = false;
      continue;
    }
    bool in_string = false, escaped = false;
    std::size_t end = std::string_view::npos;
    for (std::size_t k = start; k < in.size(); ++k) {
      const char ch = in[k];
      if (in_string) {
        if (escaped) escaped = false;
        else if (ch == '\\') escaped = true;
        else if (ch == '"') in_string = false;
        if (ch == '\n') {
          end = k;
          break;
        }
      } else if (ch == '"') {
        in_string = true;
      } else if (ch == ';' || ch == '\n') {
        end = k;
        break;
      }
    }
    if (end == std::string_view::npos) {
      if (in.size() - start > kMaxRequestBytes) {
        start = in.size();
        discarding_ = true;
        return Step::TooLong;
      }
      return Step::NeedMore;
    }
    request = trim(in.substr(start, end - start));
    start = end + 1;
    return request.size() > kMaxRequestBytes ? Step::TooLong : Step::Request;
  }
}

bool parse_request(std::string_view req, Request& out, std::string& error) {
  if (req.size() < 2 || req.front() != '?') {
    error = "expected ?NAME; or ?NAME=JSON; got: " + quote(req);
    return false;
  }
  std::size_t i = 1;
  while (i < req.size() && ((req[i] >= 'A' && req[i] <= 'Z') || (req[i] >= '0' && req[i] <= '9') || req[i] == '_')) ++i;
  out.name = req.substr(1, i - 1);
  out.args = {};
  if (i < req.size()) {
    if (req[i] != '=') {
      error = "malformed request: " + quote(req);
      return false;
    }
    out.args = trim(req.substr(i + 1));
  }
  return true;
}

}  // namespace rapport::daemon

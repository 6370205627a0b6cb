#include "fcl_lexer.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace rapport::fuzzy::detail {

namespace {
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_ident_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_ident(char c) { return is_ident_start(c) || is_digit(c); }
}  // namespace

bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

void Lexer::advance() {
  if (pos_ >= src_.size()) return;
  if (src_[pos_] == '\n') ++line_, column_ = 1;
  else ++column_;
  ++pos_;
}

bool Lexer::skip_space_and_comments(Token& err) {
  for (;;) {
    const char c = peek();
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
      advance();
    } else if (c == '/' && peek(1) == '/') {
      while (pos_ < src_.size() && peek() != '\n') advance();
    } else if (c == '(' && peek(1) == '*') {
      err.line = line_, err.column = column_, err.offset = pos_;
      advance(), advance();
      for (;;) {
        if (pos_ >= src_.size()) {
          error_ = "unterminated comment '(*'";
          return false;
        }
        if (peek() == '*' && peek(1) == ')') {
          advance(), advance();
          break;
        }
        advance();
      }
    } else {
      return true;
    }
  }
}

Token Lexer::next() {
  Token t;
  if (!skip_space_and_comments(t)) {
    t.kind = Token::Kind::error;
    return t;
  }
  t.line = line_, t.column = column_, t.offset = pos_;
  const std::size_t start = pos_;
  const char c = peek();
  if (c == '\0' && pos_ >= src_.size()) {
    t.kind = Token::Kind::end;
    return t;
  }
  if (is_ident_start(c)) {
    while (is_ident(peek())) advance();
    t.kind = Token::Kind::ident;
    t.text = src_.substr(start, pos_ - start);
    return t;
  }
  const bool sign = (c == '-' || c == '+');
  const char d = sign ? peek(1) : c;
  if (is_digit(d) || (d == '.' && is_digit(sign ? peek(2) : peek(1)))) {
    if (sign) advance();
    while (is_digit(peek())) advance();
    if (peek() == '.' && peek(1) != '.') {
      advance();
      while (is_digit(peek())) advance();
    }
    if ((peek() == 'e' || peek() == 'E') &&
        (is_digit(peek(1)) || ((peek(1) == '-' || peek(1) == '+') && is_digit(peek(2))))) {
      advance(), advance();
      while (is_digit(peek())) advance();
    }
    t.text = src_.substr(start, pos_ - start);
    std::string_view digits = t.text;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), t.number);
    if (ec != std::errc() || ptr != digits.data() + digits.size() || !std::isfinite(t.number)) {
      error_ = "bad number '" + std::string(t.text) + "'";
      t.kind = Token::Kind::error;
      return t;
    }
    t.kind = Token::Kind::number;
    return t;
  }
  static constexpr std::string_view two[] = {":=", ".."};
  for (std::string_view s : two) {
    if (c == s[0] && peek(1) == s[1]) {
      advance(), advance();
      t.kind = Token::Kind::symbol;
      t.text = src_.substr(start, 2);
      return t;
    }
  }
  if (c == ':' || c == ';' || c == '(' || c == ')' || c == ',' || c == '|' || c == '-' || c == '+') {
    advance();
    t.kind = Token::Kind::symbol;
    t.text = src_.substr(start, 1);
    return t;
  }
  char buf[48];
  if (std::isprint(static_cast<unsigned char>(c))) std::snprintf(buf, sizeof buf, "unexpected character '%c'", c);
  else std::snprintf(buf, sizeof buf, "unexpected byte 0x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
  error_ = buf;
  t.kind = Token::Kind::error;
  return t;
}

}  // namespace rapport::fuzzy::detail

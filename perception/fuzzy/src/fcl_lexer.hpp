// Tokens of FCL: identifiers (keywords are identifiers compared without
// case), numbers, and the few symbols. Comments: // to end of line, (* *).
#pragma once

#include <string>
#include <string_view>

namespace rapport::fuzzy::detail {

struct Token {
  enum class Kind { ident, number, symbol, end, error };
  Kind kind = Kind::end;
  std::string_view text;  // a view into the source
  double number = 0.0;
  int line = 1;
  int column = 1;
  std::size_t offset = 0;  // byte offset of the first character
};

class Lexer {
 public:
  explicit Lexer(std::string_view src) : src_(src) {}
  // The next token; Kind::error carries a message in `error()`.
  Token next();
  const std::string& error() const { return error_; }

 private:
  bool skip_space_and_comments(Token& err);
  char peek(std::size_t ahead = 0) const { return pos_ + ahead < src_.size() ? src_[pos_ + ahead] : '\0'; }
  void advance();
  std::string_view src_;
  std::size_t pos_ = 0;
  int line_ = 1, column_ = 1;
  std::string error_;
};

bool iequals(std::string_view a, std::string_view b) noexcept;

}  // namespace rapport::fuzzy::detail

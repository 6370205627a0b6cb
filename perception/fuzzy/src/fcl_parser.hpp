// The FCL reader's parser, shared by fcl.cpp (function block, variables,
// terms) and fcl_rules.cpp (rule blocks, rules, name resolution).
// Internal to rapport_fuzzy.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fcl_lexer.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"

namespace rapport::fuzzy {

namespace detail {

struct ParseError {
  int line, column;
  std::string message;
};

struct Declared {
  bool output = false;
  std::size_t index = 0;
  Token where;
  bool defined = false;  // FUZZIFY / DEFUZZIFY seen
};

// A name in a rule, resolved at the end.
struct PendingRef {
  Token variable, term;
  std::size_t block, rule, slot;  // slot into antecedent or consequent
  bool conclusion;
};

class Parser {
 public:
  Parser(std::string_view src, const FclOptions& opt) : src_(src), lex_(src), opt_(opt) {}

  Result<Engine> run(std::string_view source_name);

 private:
  [[noreturn]] void fail(const Token& t, std::string msg) { throw ParseError{t.line, t.column, std::move(msg)}; }

  static std::string describe(const Token& t) {
    if (t.kind == Token::Kind::end) return "end of file";
    return "'" + std::string(t.text) + "'";
  }

  void shift() {
    tok_ = lex_.next();
    if (tok_.kind == Token::Kind::error) fail(tok_, lex_.error());
  }
  bool is_kw(std::string_view kw) const { return tok_.kind == Token::Kind::ident && iequals(tok_.text, kw); }
  bool is_sym(std::string_view s) const { return tok_.kind == Token::Kind::symbol && tok_.text == s; }
  void expect_sym(std::string_view s, std::string_view context) {
    if (!is_sym(s))
      fail(tok_, "expected '" + std::string(s) + "' " + std::string(context) + ", found " + describe(tok_));
    shift();
  }
  void expect_kw(std::string_view kw, std::string_view context) {
    if (!is_kw(kw))
      fail(tok_, "expected " + std::string(kw) + " " + std::string(context) + ", found " + describe(tok_));
    shift();
  }
  Token ident(std::string_view what) {
    if (tok_.kind != Token::Kind::ident) fail(tok_, "expected " + std::string(what) + ", found " + describe(tok_));
    Token t = tok_;
    shift();
    return t;
  }
  // A variable or term name inside a rule: never one of the rule keywords.
  Token rule_name(std::string_view what) {
    for (const char* kw : {"IF", "IS", "NOT", "AND", "OR", "THEN", "WITH"})
      if (is_kw(kw)) fail(tok_, "expected " + std::string(what) + ", found keyword " + describe(tok_));
    return ident(what);
  }
  double number(std::string_view what) {
    bool negative = false;
    if (is_sym("-") || is_sym("+")) negative = tok_.text == "-", shift();
    double v = 0.0;
    if (tok_.kind == Token::Kind::number) v = tok_.number;
    else if (is_kw("inf")) v = kInf;
    else if (is_kw("nan") && !negative) v = kNaN;
    else fail(tok_, "expected " + std::string(what) + ", found " + describe(tok_));
    shift();
    return negative ? -v : v;
  }

  void parse_function_block();
  bool is_block_keyword() const;

  void parse_var_block();

  Declared& declared(const Token& n, bool output, const char* block);

  void parse_range(double& lo, double& hi);

  Term parse_term(const std::vector<Term>& existing);

  void parse_fuzzify();

  static std::optional<SNorm> accumulation(std::string_view s);

  void set_accu(std::size_t output, SNorm op, const Token& at);

  void parse_defuzzify();

  void parse_ruleblock();

  Rule parse_rule(std::size_t bi, std::size_t ri);

  void parse_or(Rule& r, std::size_t bi, std::size_t ri);
  void parse_and(Rule& r, std::size_t bi, std::size_t ri);
  void parse_factor(Rule& r, std::size_t bi, std::size_t ri);

  void resolve();

  std::string_view src_;
  detail::Lexer lex_;
  FclOptions opt_;
  Token tok_, fb_, end_;
  int depth_ = 0;
  std::string name_;
  std::vector<InputVariable> inputs_;
  std::vector<OutputVariable> outputs_;
  std::vector<RuleBlock> blocks_;
  std::vector<std::optional<std::pair<SNorm, Token>>> block_accu_;
  std::map<std::string, Declared> vars_;
  std::map<std::size_t, SNorm> accu_;
  std::vector<PendingRef> pending_;
};

}  // namespace detail
}  // namespace rapport::fuzzy

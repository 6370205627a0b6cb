// Recursive-descent FCL reader. Names used by rules are resolved after the
// whole function block is read, so block order is free; every error points
// at the token that caused it. Internally errors unwind as a local exception
// that never leaves parse_fcl().
#include "rapport/fuzzy/fcl.hpp"

#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "fcl_lexer.hpp"

namespace rapport::fuzzy {

namespace {

using detail::iequals;
using detail::Token;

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

  Result<Engine> run(std::string_view source_name) {
    try {
      shift();
      parse_function_block();
      resolve();
    } catch (const ParseError& e) {
      std::ostringstream os;
      os << source_name << ':' << e.line << ':' << e.column << ": " << e.message;
      return Result<Engine>::error(os.str());
    }
    Result<Engine> e = Engine::create(name_, std::move(inputs_), std::move(outputs_), std::move(blocks_),
                                      opt_.integration);
    if (!e) {
      std::ostringstream os;
      os << source_name << ':' << fb_.line << ':' << fb_.column << ": " << e.message();
      return Result<Engine>::error(os.str());
    }
    return e;
  }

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
    if (!is_sym(s)) fail(tok_, "expected '" + std::string(s) + "' " + std::string(context) + ", found " + describe(tok_));
    shift();
  }
  void expect_kw(std::string_view kw, std::string_view context) {
    if (!is_kw(kw)) fail(tok_, "expected " + std::string(kw) + " " + std::string(context) + ", found " + describe(tok_));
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

  void parse_function_block() {
    fb_ = tok_;
    expect_kw("FUNCTION_BLOCK", "at the start of the file");
    if (tok_.kind == Token::Kind::ident && !is_block_keyword()) name_ = std::string(ident("a name").text);
    for (;;) {
      if (is_kw("VAR_INPUT") || is_kw("VAR_OUTPUT")) parse_var_block();
      else if (is_kw("FUZZIFY")) parse_fuzzify();
      else if (is_kw("DEFUZZIFY")) parse_defuzzify();
      else if (is_kw("RULEBLOCK")) parse_ruleblock();
      else if (is_kw("END_FUNCTION_BLOCK")) break;
      else fail(tok_, "expected VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY, RULEBLOCK or END_FUNCTION_BLOCK, found " + describe(tok_));
    }
    end_ = tok_;
    shift();
    if (tok_.kind != Token::Kind::end) fail(tok_, "unexpected " + describe(tok_) + " after END_FUNCTION_BLOCK");
  }
  bool is_block_keyword() const {
    return is_kw("VAR_INPUT") || is_kw("VAR_OUTPUT") || is_kw("FUZZIFY") || is_kw("DEFUZZIFY") ||
           is_kw("RULEBLOCK") || is_kw("END_FUNCTION_BLOCK");
  }

  void parse_var_block() {
    const bool output = is_kw("VAR_OUTPUT");
    shift();
    while (!is_kw("END_VAR")) {
      if (tok_.kind != Token::Kind::ident) fail(tok_, "expected a variable name or END_VAR, found " + describe(tok_));
      Token n = ident("a variable name");
      expect_sym(":", "after the variable name");
      Token type = ident("a type");
      if (!iequals(type.text, "REAL")) fail(type, "unsupported type '" + std::string(type.text) + "' (only REAL)");
      expect_sym(";", "after the type");
      const std::string key(n.text);
      if (vars_.count(key)) fail(n, "variable '" + key + "' declared twice");
      Declared d{output, output ? outputs_.size() : inputs_.size(), n, false};
      if (output) {
        outputs_.push_back({});
        outputs_.back().name = key;
        outputs_.back().resolution = opt_.resolution;
      } else {
        inputs_.push_back({});
        inputs_.back().name = key;
      }
      vars_.emplace(key, d);
    }
    shift();
  }

  Declared& declared(const Token& n, bool output, const char* block) {
    auto it = vars_.find(std::string(n.text));
    if (it == vars_.end() || it->second.output != output)
      fail(n, std::string(block) + " names '" + std::string(n.text) + "', which is not a " +
                  (output ? "VAR_OUTPUT" : "VAR_INPUT") + " variable");
    if (it->second.defined) fail(n, std::string("second ") + block + " block for '" + std::string(n.text) + "'");
    it->second.defined = true;
    return it->second;
  }

  void parse_range(double& lo, double& hi) {
    const Token at = tok_;
    shift();
    expect_sym(":=", "after RANGE");
    expect_sym("(", "to open the RANGE");
    lo = number("the range minimum");
    expect_sym("..", "between the range bounds");
    hi = number("the range maximum");
    expect_sym(")", "to close the RANGE");
    expect_sym(";", "after the RANGE");
    if (!(lo < hi) || !std::isfinite(lo) || !std::isfinite(hi)) fail(at, "bad RANGE: needs finite minimum < maximum");
  }

  Term parse_term(const std::vector<Term>& existing) {
    shift();  // TERM
    Token n = ident("a term name");
    for (const Term& t : existing)
      if (t.name() == n.text) fail(n, "term '" + std::string(n.text) + "' defined twice");
    expect_sym(":=", "after the term name");
    const std::string name(n.text);
    std::optional<Term> term;
    if (is_sym("(")) {
      std::vector<Knot> pts;
      while (is_sym("(")) {
        shift();
        const double x = number("a point's x");
        expect_sym(",", "between a point's x and y");
        const double y = number("a point's y");
        expect_sym(")", "to close the point");
        pts.push_back({x, y});
      }
      term = Term::discrete(name, std::move(pts));
    } else if (tok_.kind == Token::Kind::number || is_sym("-") || is_sym("+")) {
      term = Term::singleton(name, number("a singleton value"));
    } else {
      Token shape = ident("a term shape, a number or points");
      std::vector<double> p;
      while (!is_sym(";")) p.push_back(number("a term parameter or ';'"));
      struct Shape { const char* name; std::size_t n; };
      static constexpr Shape shapes[] = {{"Triangle", 3}, {"Trapezoid", 4}, {"Ramp", 2}, {"Rectangle", 2}, {"Gaussian", 2}};
      const Shape* s = nullptr;
      for (const Shape& c : shapes)
        if (iequals(shape.text, c.name)) s = &c;
      if (!s) fail(shape, "unknown term shape '" + std::string(shape.text) +
                              "' (expected Triangle, Trapezoid, Ramp, Rectangle, Gaussian, a number or points)");
      if (p.size() != s->n && p.size() != s->n + 1)
        fail(shape, std::string(s->name) + " takes " + std::to_string(s->n) + " parameters (and an optional height), found " +
                        std::to_string(p.size()));
      const double h = p.size() > s->n ? p[s->n] : 1.0;
      switch (s - shapes) {
        case 0: term = Term::triangle(name, p[0], p[1], p[2], h); break;
        case 1: term = Term::trapezoid(name, p[0], p[1], p[2], p[3], h); break;
        case 2: term = Term::ramp(name, p[0], p[1], h); break;
        case 3: term = Term::rectangle(name, p[0], p[1], h); break;
        default: term = Term::gaussian(name, p[0], p[1], h); break;
      }
    }
    expect_sym(";", "after the term");
    if (Status st = check_term(*term); !st) fail(n, st.message());
    return std::move(*term);
  }

  void parse_fuzzify() {
    shift();
    Token n = ident("an input variable name");
    InputVariable& v = inputs_[declared(n, false, "FUZZIFY").index];
    while (!is_kw("END_FUZZIFY")) {
      if (is_kw("TERM")) {
        const Token at = tok_;
        Term t = parse_term(v.terms);
        if (t.kind() == TermKind::singleton) fail(at, "term '" + t.name() + "': singletons are output levels (METHOD : COGS); fuzzylite reads them as constants");
        v.terms.push_back(std::move(t));
      } else if (is_kw("RANGE")) {
        parse_range(v.minimum, v.maximum);
      } else {
        fail(tok_, "expected TERM, RANGE or END_FUZZIFY, found " + describe(tok_));
      }
    }
    if (v.terms.empty()) fail(tok_, "FUZZIFY '" + v.name + "' defines no terms");
    shift();
  }

  static std::optional<SNorm> accumulation(std::string_view s) {
    if (iequals(s, "MAX")) return SNorm::maximum;
    if (iequals(s, "BSUM")) return SNorm::bounded_sum;
    return std::nullopt;
  }

  void set_accu(std::size_t output, SNorm op, const Token& at) {
    auto it = accu_.find(output);
    if (it != accu_.end() && it->second != op)
      fail(at, "ACCU for '" + outputs_[output].name + "' conflicts with an earlier ACCU");
    accu_[output] = op;
  }

  void parse_defuzzify() {
    shift();
    Token n = ident("an output variable name");
    const std::size_t index = declared(n, true, "DEFUZZIFY").index;
    OutputVariable& v = outputs_[index];
    bool ranged = false, method = false;
    std::optional<Token> singleton, shape;
    while (!is_kw("END_DEFUZZIFY")) {
      if (is_kw("TERM")) {
        const Token at = tok_;
        v.terms.push_back(parse_term(v.terms));
        auto& first = v.terms.back().kind() == TermKind::singleton ? singleton : shape;
        if (!first) first = at;
      } else if (is_kw("RANGE")) {
        parse_range(v.minimum, v.maximum);
        ranged = true;
      } else if (is_kw("METHOD")) {
        shift();
        expect_sym(":", "after METHOD");
        Token m = ident("a defuzzification method");
        static constexpr std::pair<const char*, Defuzzifier> methods[] = {
            {"COG", Defuzzifier::centroid},          {"COGS", Defuzzifier::weighted_average},
            {"COA", Defuzzifier::bisector},          {"MM", Defuzzifier::mean_of_maximum},
            {"MOM", Defuzzifier::mean_of_maximum},   {"LM", Defuzzifier::smallest_of_maximum},
            {"RM", Defuzzifier::largest_of_maximum}};
        bool found = false;
        for (const auto& [k, d] : methods)
          if (iequals(m.text, k)) v.defuzzifier = d, found = true;
        if (!found) fail(m, "unknown METHOD '" + std::string(m.text) + "' (expected COG, COGS, COA, MM, MOM, LM or RM)");
        expect_sym(";", "after the METHOD");
        method = true;
      } else if (is_kw("DEFAULT")) {
        shift();
        expect_sym(":=", "after DEFAULT");
        // NC ("no change") has no meaning for a stateless engine shared by
        // many particles: it reads as NaN, i.e. "no rule fired".
        if (is_kw("NC")) v.default_value = kNaN, shift();
        else v.default_value = number("a number, NAN or NC");
        if (is_sym("|")) shift(), expect_kw("NC", "after '|'");
        expect_sym(";", "after the DEFAULT");
      } else if (is_kw("ACCU")) {
        Token at = tok_;
        shift();
        expect_sym(":", "after ACCU");
        Token op = ident("an accumulation operator");
        auto a = accumulation(op.text);
        if (!a) fail(op, "unsupported ACCU '" + std::string(op.text) + "' (expected MAX or BSUM)");
        set_accu(index, *a, at);
        expect_sym(";", "after the ACCU");
      } else {
        fail(tok_, "expected TERM, RANGE, METHOD, DEFAULT, ACCU or END_DEFUZZIFY, found " + describe(tok_));
      }
    }
    if (v.terms.empty()) fail(tok_, "DEFUZZIFY '" + v.name + "' defines no terms");
    if (!method) fail(tok_, "DEFUZZIFY '" + v.name + "' has no METHOD");
    if (v.defuzzifier == Defuzzifier::weighted_average && shape)
      fail(*shape, "METHOD : COGS needs singleton terms (TERM t := value;)");
    if (v.defuzzifier != Defuzzifier::weighted_average && singleton)
      fail(*singleton, std::string("singleton terms need METHOD : COGS, not ") + to_string(v.defuzzifier) +
                           " (fuzzylite would read them as constant memberships)");
    if (!ranged && v.defuzzifier != Defuzzifier::weighted_average)
      fail(tok_, "DEFUZZIFY '" + v.name + "' needs a RANGE for METHOD : " + to_string(v.defuzzifier));
    shift();
  }

  void parse_ruleblock() {
    shift();
    RuleBlock b;
    if (tok_.kind == Token::Kind::ident && !is_kw("AND") && !is_kw("OR") && !is_kw("ACT") && !is_kw("ACCU") &&
        !is_kw("RULE") && !is_kw("END_RULEBLOCK"))
      b.name = std::string(ident("a rule block name").text);
    const std::size_t bi = blocks_.size();
    std::optional<std::pair<SNorm, Token>> accu;
    while (!is_kw("END_RULEBLOCK")) {
      if (is_kw("AND") || is_kw("ACT")) {
        const bool act = is_kw("ACT");
        shift();
        expect_sym(":", act ? "after ACT" : "after AND");
        Token op = ident("MIN or PROD");
        if (iequals(op.text, "MIN")) (act ? b.implication : b.conjunction) = TNorm::minimum;
        else if (iequals(op.text, "PROD")) (act ? b.implication : b.conjunction) = TNorm::product;
        else fail(op, "unsupported " + std::string(act ? "ACT" : "AND") + " '" + std::string(op.text) + "' (expected MIN or PROD)");
        expect_sym(";", "after the operator");
      } else if (is_kw("OR")) {
        shift();
        expect_sym(":", "after OR");
        Token op = ident("MAX, ASUM or BSUM");
        if (iequals(op.text, "MAX")) b.disjunction = SNorm::maximum;
        else if (iequals(op.text, "ASUM")) b.disjunction = SNorm::probabilistic_sum;
        else if (iequals(op.text, "BSUM")) b.disjunction = SNorm::bounded_sum;
        else fail(op, "unsupported OR '" + std::string(op.text) + "' (expected MAX, ASUM or BSUM)");
        expect_sym(";", "after the operator");
      } else if (is_kw("ACCU")) {
        Token at = tok_;
        shift();
        expect_sym(":", "after ACCU");
        Token op = ident("an accumulation operator");
        auto a = accumulation(op.text);
        if (!a) fail(op, "unsupported ACCU '" + std::string(op.text) + "' (expected MAX or BSUM)");
        accu = std::make_pair(*a, at);
        expect_sym(";", "after the ACCU");
      } else if (is_kw("RULE")) {
        b.rules.push_back(parse_rule(bi, b.rules.size()));
      } else {
        fail(tok_, "expected AND, OR, ACT, ACCU, RULE or END_RULEBLOCK, found " + describe(tok_));
      }
    }
    if (b.rules.empty()) fail(tok_, "RULEBLOCK" + (b.name.empty() ? std::string() : " '" + b.name + "'") + " has no rules");
    block_accu_.push_back(accu);
    blocks_.push_back(std::move(b));
    shift();
  }

  Rule parse_rule(std::size_t bi, std::size_t ri) {
    shift();  // RULE
    Rule r;
    if (tok_.kind == Token::Kind::number || tok_.kind == Token::Kind::ident) r.label = std::string(tok_.text), shift();
    else fail(tok_, "expected a rule number, found " + describe(tok_));
    expect_sym(":", "after the rule number");
    const std::size_t text_begin = tok_.offset;
    expect_kw("IF", "to start the rule");
    parse_or(r, bi, ri);
    expect_kw("THEN", "after the rule's condition");
    for (;;) {
      Token var = rule_name("an output variable");
      expect_kw("IS", "after '" + std::string(var.text) + "'");
      Token term = rule_name("a term");
      pending_.push_back({var, term, bi, ri, r.consequent.size(), true});
      r.consequent.push_back({});
      if (is_sym(",") || is_kw("AND")) shift();
      else break;
    }
    if (is_kw("WITH")) {
      Token at = tok_;
      shift();
      r.weight = number("a rule weight");
      if (!(r.weight >= 0.0 && r.weight <= 1.0)) fail(at, "rule weight must be in [0, 1]");
    }
    std::string text(src_.substr(text_begin, tok_.offset - text_begin));
    std::string compact;
    for (char c : text) {
      const bool space = c == ' ' || c == '\t' || c == '\n' || c == '\r';
      if (space && (compact.empty() || compact.back() == ' ')) continue;
      compact += space ? ' ' : c;
    }
    while (!compact.empty() && compact.back() == ' ') compact.pop_back();
    r.text = compact;
    expect_sym(";", "to end the rule");
    return r;
  }

  void parse_or(Rule& r, std::size_t bi, std::size_t ri) {
    parse_and(r, bi, ri);
    while (is_kw("OR")) {
      shift();
      parse_and(r, bi, ri);
      r.antecedent.push_back({RuleOp::Kind::or_, false, 0, 0});
    }
  }
  void parse_and(Rule& r, std::size_t bi, std::size_t ri) {
    parse_factor(r, bi, ri);
    while (is_kw("AND")) {
      shift();
      parse_factor(r, bi, ri);
      r.antecedent.push_back({RuleOp::Kind::and_, false, 0, 0});
    }
  }
  void parse_factor(Rule& r, std::size_t bi, std::size_t ri) {
    if (++depth_ > 64) fail(tok_, "condition nested too deeply");
    if (is_sym("(")) {
      shift();
      parse_or(r, bi, ri);
      expect_sym(")", "to close the parenthesis");
    } else {
      Token var = rule_name("an input variable or '('");
      expect_kw("IS", "after '" + std::string(var.text) + "'");
      bool negated = false;
      if (is_kw("NOT")) negated = true, shift();
      Token term = rule_name("a term");
      pending_.push_back({var, term, bi, ri, r.antecedent.size(), false});
      r.antecedent.push_back({RuleOp::Kind::is, negated, 0, 0});
    }
    --depth_;
  }

  void resolve() {
    for (const PendingRef& p : pending_) {
      auto it = vars_.find(std::string(p.variable.text));
      if (it == vars_.end()) fail(p.variable, "unknown variable '" + std::string(p.variable.text) + "'");
      const Declared& d = it->second;
      if (p.conclusion != d.output)
        fail(p.variable, "'" + std::string(p.variable.text) + "' is an " + (d.output ? "output" : "input") + " variable; " +
                             (p.conclusion ? "conclusions name outputs" : "conditions test inputs"));
      const int t = d.output ? outputs_[d.index].term_index(p.term.text) : inputs_[d.index].term_index(p.term.text);
      if (t < 0) fail(p.term, "unknown term '" + std::string(p.term.text) + "' of '" + std::string(p.variable.text) + "'");
      Rule& r = blocks_[p.block].rules[p.rule];
      if (p.conclusion) {
        r.consequent[p.slot] = {static_cast<std::uint16_t>(d.index), static_cast<std::uint16_t>(t)};
        if (block_accu_[p.block]) set_accu(d.index, block_accu_[p.block]->first, block_accu_[p.block]->second);
      } else {
        r.antecedent[p.slot].variable = static_cast<std::uint16_t>(d.index);
        r.antecedent[p.slot].term = static_cast<std::uint16_t>(t);
      }
    }
    std::vector<bool> concluded(outputs_.size(), false);
    for (const PendingRef& p : pending_)
      if (p.conclusion) concluded[vars_.at(std::string(p.variable.text)).index] = true;
    for (const auto& [name, d] : vars_) {
      if (!d.defined) fail(d.where, "'" + name + "' is declared but has no " + (d.output ? "DEFUZZIFY" : "FUZZIFY") + " block");
      if (d.output && !concluded[d.index]) fail(d.where, "output '" + name + "' is the conclusion of no rule");
    }
    if (blocks_.empty()) fail(end_, "no RULEBLOCK");
    for (const auto& [o, op] : accu_) outputs_[o].aggregation = op;
  }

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

}  // namespace

Result<Engine> parse_fcl(std::string_view text, std::string_view source_name, const FclOptions& options) {
  Parser p(text, options);
  return p.run(source_name);
}

Result<Engine> load_fcl(const std::string& path, const FclOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Result<Engine>::error(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_fcl(ss.str(), path, options);
}

}  // namespace rapport::fuzzy

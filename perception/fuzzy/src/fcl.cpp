// Recursive-descent FCL reader. Names used by rules are resolved after the
// whole function block is read, so block order is free; every error points
// at the token that caused it. Internally errors unwind as a local exception
// that never leaves parse_fcl(). Here: the function block, variables,
// FUZZIFY / DEFUZZIFY and terms; rule blocks are in fcl_rules.cpp.
#include "rapport/perception/fuzzy/fcl.hpp"

#include <sstream>

#include "fcl_parser.hpp"
#include "rapport/hal/text_file.hpp"

namespace rapport::fuzzy {

namespace detail {

Result<Engine> Parser::run(std::string_view source_name) {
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

void Parser::parse_function_block() {
  fb_ = tok_;
  expect_kw("FUNCTION_BLOCK", "at the start of the file");
  if (tok_.kind == Token::Kind::ident && !is_block_keyword()) name_ = std::string(ident("a name").text);
  for (;;) {
    if (is_kw("VAR_INPUT") || is_kw("VAR_OUTPUT")) parse_var_block();
    else if (is_kw("FUZZIFY")) parse_fuzzify();
    else if (is_kw("DEFUZZIFY")) parse_defuzzify();
    else if (is_kw("RULEBLOCK")) parse_ruleblock();
    else if (is_kw("END_FUNCTION_BLOCK")) break;
    else
      fail(tok_, "expected VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY, RULEBLOCK or END_FUNCTION_BLOCK, found " +
                     describe(tok_));
  }
  end_ = tok_;
  shift();
  if (tok_.kind != Token::Kind::end) fail(tok_, "unexpected " + describe(tok_) + " after END_FUNCTION_BLOCK");
}

bool Parser::is_block_keyword() const {
  return is_kw("VAR_INPUT") || is_kw("VAR_OUTPUT") || is_kw("FUZZIFY") || is_kw("DEFUZZIFY") || is_kw("RULEBLOCK") ||
         is_kw("END_FUNCTION_BLOCK");
}

void Parser::parse_var_block() {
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

Declared& Parser::declared(const Token& n, bool output, const char* block) {
  auto it = vars_.find(std::string(n.text));
  if (it == vars_.end() || it->second.output != output)
    fail(n, std::string(block) + " names '" + std::string(n.text) + "', which is not a " +
                (output ? "VAR_OUTPUT" : "VAR_INPUT") + " variable");
  if (it->second.defined) fail(n, std::string("second ") + block + " block for '" + std::string(n.text) + "'");
  it->second.defined = true;
  return it->second;
}

void Parser::parse_range(double& lo, double& hi) {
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

Term Parser::parse_term(const std::vector<Term>& existing) {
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
    struct Shape {
      const char* name;
      std::size_t n;
    };
    static constexpr Shape shapes[] = {
        {"Triangle", 3}, {"Trapezoid", 4}, {"Ramp", 2}, {"Rectangle", 2}, {"Gaussian", 2}};
    const Shape* s = nullptr;
    for (const Shape& c : shapes)
      if (iequals(shape.text, c.name)) s = &c;
    if (!s)
      fail(shape, "unknown term shape '" + std::string(shape.text) +
                      "' (expected Triangle, Trapezoid, Ramp, Rectangle, Gaussian, a number or points)");
    if (p.size() != s->n && p.size() != s->n + 1)
      fail(shape, std::string(s->name) + " takes " + std::to_string(s->n) +
                      " parameters (and an optional height), found " + std::to_string(p.size()));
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

void Parser::parse_fuzzify() {
  shift();
  Token n = ident("an input variable name");
  InputVariable& v = inputs_[declared(n, false, "FUZZIFY").index];
  while (!is_kw("END_FUZZIFY")) {
    if (is_kw("TERM")) {
      const Token at = tok_;
      Term t = parse_term(v.terms);
      if (t.kind() == TermKind::singleton)
        fail(at, "term '" + t.name() +
                     "': singletons are output levels (METHOD : COGS); fuzzylite reads them as constants");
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

std::optional<SNorm> Parser::accumulation(std::string_view s) {
  if (iequals(s, "MAX")) return SNorm::maximum;
  if (iequals(s, "BSUM")) return SNorm::bounded_sum;
  return std::nullopt;
}

void Parser::set_accu(std::size_t output, SNorm op, const Token& at) {
  auto it = accu_.find(output);
  if (it != accu_.end() && it->second != op)
    fail(at, "ACCU for '" + outputs_[output].name + "' conflicts with an earlier ACCU");
  accu_[output] = op;
}

void Parser::parse_defuzzify() {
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
          {"COG", Defuzzifier::centroid},         {"COGS", Defuzzifier::weighted_average},
          {"COA", Defuzzifier::bisector},         {"MM", Defuzzifier::mean_of_maximum},
          {"MOM", Defuzzifier::mean_of_maximum},  {"LM", Defuzzifier::smallest_of_maximum},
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

}  // namespace detail

Result<Engine> parse_fcl(std::string_view text, std::string_view source_name, const FclOptions& options) {
  detail::Parser p(text, options);
  return p.run(source_name);
}

Result<Engine> load_fcl(const std::string& path, const FclOptions& options) {
  auto text = hal::read_text_file(path);
  if (!text) return text.status();
  return parse_fcl(text.value(), path, options);
}

}  // namespace rapport::fuzzy

// FCL rule blocks: operators, rules (IF ... THEN ... WITH w;) parsed into
// postfix antecedents, and the resolution of the names they use once the
// whole function block is read.
#include "fcl_parser.hpp"

namespace rapport::fuzzy::detail {

void Parser::parse_ruleblock() {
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
      else
        fail(op, "unsupported " + std::string(act ? "ACT" : "AND") + " '" + std::string(op.text) +
                     "' (expected MIN or PROD)");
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
  if (b.rules.empty())
    fail(tok_, "RULEBLOCK" + (b.name.empty() ? std::string() : " '" + b.name + "'") + " has no rules");
  block_accu_.push_back(accu);
  blocks_.push_back(std::move(b));
  shift();
}

Rule Parser::parse_rule(std::size_t bi, std::size_t ri) {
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

void Parser::parse_or(Rule& r, std::size_t bi, std::size_t ri) {
  parse_and(r, bi, ri);
  while (is_kw("OR")) {
    shift();
    parse_and(r, bi, ri);
    r.antecedent.push_back({RuleOp::Kind::or_, false, 0, 0});
  }
}

void Parser::parse_and(Rule& r, std::size_t bi, std::size_t ri) {
  parse_factor(r, bi, ri);
  while (is_kw("AND")) {
    shift();
    parse_factor(r, bi, ri);
    r.antecedent.push_back({RuleOp::Kind::and_, false, 0, 0});
  }
}

void Parser::parse_factor(Rule& r, std::size_t bi, std::size_t ri) {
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

void Parser::resolve() {
  for (const PendingRef& p : pending_) {
    auto it = vars_.find(std::string(p.variable.text));
    if (it == vars_.end()) fail(p.variable, "unknown variable '" + std::string(p.variable.text) + "'");
    const Declared& d = it->second;
    if (p.conclusion != d.output)
      fail(p.variable, "'" + std::string(p.variable.text) + "' is an " + (d.output ? "output" : "input") +
                           " variable; " + (p.conclusion ? "conclusions name outputs" : "conditions test inputs"));
    const int t = d.output ? outputs_[d.index].term_index(p.term.text) : inputs_[d.index].term_index(p.term.text);
    if (t < 0)
      fail(p.term, "unknown term '" + std::string(p.term.text) + "' of '" + std::string(p.variable.text) + "'");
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
    if (!d.defined)
      fail(d.where, "'" + name + "' is declared but has no " + (d.output ? "DEFUZZIFY" : "FUZZIFY") + " block");
    if (d.output && !concluded[d.index]) fail(d.where, "output '" + name + "' is the conclusion of no rule");
  }
  if (blocks_.empty()) fail(end_, "no RULEBLOCK");
  for (const auto& [o, op] : accu_) outputs_[o].aggregation = op;
}

}  // namespace rapport::fuzzy::detail

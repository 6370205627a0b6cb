// fuzzylite 6.0 as the reference peer (GPL: tests and benchmarks only).
//
// fuzzylite's FclImporter reads some FCL differently from IEC 61131-7 and
// from rapport; adapt_for_fuzzylite() rewrites a file into the form it reads
// the way we do and lists each rewrite, so the parity test documents them:
//  * rule keywords must be lower case (IF/IS/NOT/AND/OR/THEN/WITH upper case
//    leave every rule unloaded: the engine then silently answers DEFAULT);
//  * (* ... *) comments are rejected inside the function block;
//  * ACCU is only accepted inside DEFUZZIFY, not in RULEBLOCK;
//  * DEFAULT := NC is rejected (numbers and nan only);
//  * MOM is unknown (MM only);
//  * a conclusion list uses "and", not ",".
// configure_alike() then sets what an adapted file leaves unset (aggregation,
// missing operators) and the defuzzifier resolution from our engine.
#pragma once

#include <fl/Headers.h>

#include <cmath>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "rapport/perception/fuzzy/engine.hpp"

namespace rapport::fuzzy::testing {

inline std::string adapt_for_fuzzylite(std::string text, std::vector<std::string>* notes) {
  auto note = [&](const std::string& n) {
    if (notes) notes->push_back(n);
  };
  const std::regex block_comment(R"(\(\*[\s\S]*?\*\))");
  if (std::regex_search(text, block_comment)) {
    text = std::regex_replace(text, block_comment, " ");
    note("removed (* *) comments");
  }
  std::string out;
  std::size_t pos = 0;
  bool in_ruleblock = false, lowered = false, accu_moved = false, nc = false, mom = false, comma = false;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    std::string trimmed = std::regex_replace(line, std::regex(R"(^\s+)"), "");
    if (std::regex_search(trimmed, std::regex(R"(^RULEBLOCK\b)", std::regex::icase))) in_ruleblock = true;
    if (std::regex_search(trimmed, std::regex(R"(^END_RULEBLOCK\b)", std::regex::icase))) in_ruleblock = false;
    if (in_ruleblock && std::regex_search(trimmed, std::regex(R"(^ACCU\b)", std::regex::icase))) {
      accu_moved = true;  // set from our engine by configure_alike()
      continue;
    }
    if (std::regex_search(trimmed, std::regex(R"(^RULE\b)", std::regex::icase))) {
      const std::size_t colon = line.find(':');
      std::string head = line.substr(0, colon + 1), body = line.substr(colon + 1);
      for (const char* kw : {"IF", "IS", "NOT", "AND", "OR", "THEN", "WITH"}) {
        const std::regex re(std::string(R"(\b)") + kw + R"(\b)", std::regex::icase);
        std::string lower(kw);
        for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        const std::string replaced = std::regex_replace(body, re, lower);
        if (replaced != body && std::regex_search(body, std::regex(std::string(R"(\b)") + kw + R"(\b)")))
          lowered = true;
        body = replaced;
      }
      if (body.find(',') != std::string::npos) {
        body = std::regex_replace(body, std::regex(R"(\s*,\s*)"), " and ");
        comma = true;
      }
      line = head + body;
    }
    if (std::regex_search(line, std::regex(R"(DEFAULT\s*:=\s*NC\b)", std::regex::icase))) {
      line = std::regex_replace(line, std::regex(R"(NC\b)", std::regex::icase), "nan");
      nc = true;
    }
    if (std::regex_search(line, std::regex(R"(METHOD\s*:\s*MOM\b)", std::regex::icase))) {
      line = std::regex_replace(line, std::regex(R"(MOM\b)", std::regex::icase), "MM");
      mom = true;
    }
    out += line + '\n';
  }
  if (lowered) note("lower-cased rule keywords (fuzzylite ignores rules with IF/IS/AND/... in upper case)");
  if (accu_moved) note("moved RULEBLOCK ACCU to the outputs (fuzzylite rejects ACCU in RULEBLOCK)");
  if (nc) note("DEFAULT := NC read as nan (fuzzylite rejects NC)");
  if (mom) note("METHOD : MOM written MM (fuzzylite knows only MM)");
  if (comma) note("conclusions joined with 'and' instead of ',' (fuzzylite ignores the rule otherwise)");
  return out;
}

// Make fuzzylite's engine use our operators and resolution wherever the file
// leaves fuzzylite's unset; an operator fuzzylite read differently is noted.
inline void configure_alike(fl::Engine& fle, const Engine& ours, std::vector<std::string>* notes) {
  auto check = [&](const fl::Norm* had, const fl::Norm* want, const std::string& what) {
    if (had && notes && had->className() != want->className())
      notes->push_back(what + ": fuzzylite read " + had->className() + ", rapport " + want->className());
  };
  for (std::size_t o = 0; o < ours.outputs().size(); ++o) {
    const OutputVariable& v = ours.outputs()[o];
    fl::OutputVariable* ov = fle.getOutputVariable(v.name);
    if (auto* integral = dynamic_cast<fl::IntegralDefuzzifier*>(ov->getDefuzzifier()))
      integral->setResolution(v.resolution);
    if (v.defuzzifier != Defuzzifier::weighted_average) {
      fl::SNorm* agg = v.aggregation == SNorm::maximum ? static_cast<fl::SNorm*>(new fl::Maximum) : new fl::BoundedSum;
      check(ov->fuzzyOutput()->getAggregation(), agg, v.name + " ACCU");
      ov->fuzzyOutput()->setAggregation(agg);
    }
    if (!(std::isnan(v.default_value) && std::isnan(ov->getDefaultValue())) &&
        v.default_value != ov->getDefaultValue() && notes)
      notes->push_back(v.name + " DEFAULT: fuzzylite read " + std::to_string(ov->getDefaultValue()));
  }
  for (std::size_t b = 0; b < ours.rule_blocks().size(); ++b) {
    const RuleBlock& rb = ours.rule_blocks()[b];
    fl::RuleBlock* frb = fle.getRuleBlock(static_cast<std::size_t>(b));
    fl::TNorm* con = rb.conjunction == TNorm::minimum ? static_cast<fl::TNorm*>(new fl::Minimum)
                                                      : new fl::AlgebraicProduct;
    check(frb->getConjunction(), con, "AND");
    frb->setConjunction(con);
    fl::SNorm* dis = nullptr;
    switch (rb.disjunction) {
      case SNorm::maximum: dis = new fl::Maximum; break;
      case SNorm::probabilistic_sum: dis = new fl::AlgebraicSum; break;
      case SNorm::bounded_sum: dis = new fl::BoundedSum; break;
    }
    check(frb->getDisjunction(), dis, "OR");
    frb->setDisjunction(dis);
    fl::TNorm* imp = rb.implication == TNorm::minimum ? static_cast<fl::TNorm*>(new fl::Minimum)
                                                      : new fl::AlgebraicProduct;
    check(frb->getImplication(), imp, "ACT");
    frb->setImplication(imp);
  }
}

// Loads `text` into fuzzylite; nullptr (and *error) on failure or when a rule
// did not load.
inline std::unique_ptr<fl::Engine> load_fuzzylite(const std::string& text, const Engine& ours, std::string* error,
                                                  std::vector<std::string>* notes = nullptr) {
  std::unique_ptr<fl::Engine> fle;
  try {
    fle.reset(fl::FclImporter().fromString(text));
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return nullptr;
  }
  for (fl::RuleBlock* rb : fle->ruleBlocks())
    for (fl::Rule* r : rb->rules())
      if (!r->isLoaded()) {
        if (error) *error = "fuzzylite did not load rule: " + r->getText();
        return nullptr;
      }
  configure_alike(*fle, ours, notes);
  return fle;
}

inline void evaluate_fuzzylite(fl::Engine& fle, const std::vector<double>& in, std::vector<double>& out) {
  for (std::size_t i = 0; i < in.size(); ++i) fle.getInputVariable(i)->setValue(in[i]);
  fle.process();
  out.resize(fle.numberOfOutputVariables());
  for (std::size_t o = 0; o < out.size(); ++o) out[o] = fle.getOutputVariable(o)->getValue();
}

}  // namespace rapport::fuzzy::testing

// Parser features one by one on small inline domains, and error messages with line and column.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/plan_validator.hpp"

namespace mobimo::assist {
namespace {

// a small domain exercising every feature; line numbers matter for the error tests below
const char* kDomain = R"((define (domain test)
  (:requirements :typing :negative-preconditions :equality :existential-preconditions
   :universal-preconditions :conditional-effects :action-costs :object-fluents)
  (:types place thing - object
          box - (either thing place)
          ball - thing)
  (:constants table - place)
  (:predicates (on ?t - thing ?p - place) (clear ?p - place) (red ?t - thing))
  (:functions (holder ?t - thing) - place (weight ?t - thing) - number (total-cost) - number)
  (:action move
    :parameters (?t - thing ?from ?to - place)
    :precondition (and (on ?t ?from) (not (= ?from ?to)) (clear ?to))
    :effect (and (not (on ?t ?from)) (on ?t ?to) (increase (total-cost) (weight ?t))))
  (:action paint-all
    :parameters (?p - place)
    :precondition (exists (?t - thing) (on ?t ?p))
    :effect (and (forall (?t - thing) (when (on ?t ?p) (red ?t))) (increase (total-cost) 2)))
  (:action empty-check
    :parameters (?p - place)
    :precondition (forall (?t - thing) (not (on ?t ?p)))
    :effect (clear ?p))
  (:action set-holder
    :parameters (?t - thing ?p - place)
    :precondition (not (= (holder ?t) ?p))
    :effect (assign (holder ?t) ?p))
  (:action copy-holder
    :parameters (?a ?b - thing)
    :precondition (= (holder ?a) (holder ?b))
    :effect (assign (holder ?a) (holder ?b))))
)";

const char* kProblem = R"((define (problem p1) (:domain test)
  (:objects shelf - place b1 - box x y - ball)
  (:init (on x table) (on y shelf) (clear b1) (= (holder x) table) (= (holder y) shelf)
         (= (weight x) 3) (= (weight y) 5) (= (total-cost) 0))
  (:goal (and (on x b1) (red y)))
  (:metric minimize (total-cost)))
)";

TEST(PddlParser, ParsesDomainStructure) {
  const Domain d = parseDomain(kDomain, "test.pddl");
  EXPECT_EQ(d.name, "test");
  EXPECT_EQ(d.actions.size(), 5u);
  EXPECT_EQ(d.constants.size(), 1u);
  EXPECT_TRUE(d.uses_action_costs);
  // predicates + the compiled object fluent 'holder'
  ASSERT_TRUE(d.findPredicate("holder"));
  const Predicate& holder = d.predicates[static_cast<std::size_t>(*d.findPredicate("holder"))];
  EXPECT_TRUE(holder.is_fluent);
  EXPECT_EQ(holder.parameters.size(), 2u);
  EXPECT_EQ(d.numeric_functions.size(), 2u);
}

TEST(PddlParser, TypeWithSeveralParents) {
  const Domain d = parseDomain(kDomain, "test.pddl");
  const int box = *d.findType("box");
  EXPECT_TRUE(d.isSubtype(box, *d.findType("thing")));
  EXPECT_TRUE(d.isSubtype(box, *d.findType("place")));
  EXPECT_FALSE(d.isSubtype(*d.findType("ball"), *d.findType("place")));
  const Problem p = parseProblem(kProblem, d, "p1.pddl");
  const auto by_type = p.objectsByType(d);
  // places: table (constant), shelf, b1 (a box is a place)
  EXPECT_EQ(by_type[static_cast<std::size_t>(*d.findType("place"))].size(), 3u);
  // things: b1, x, y
  EXPECT_EQ(by_type[static_cast<std::size_t>(*d.findType("thing"))].size(), 3u);
}

TEST(PddlParser, EitherInParameters) {
  const Domain d = parseDomain(R"((define (domain e) (:requirements :typing)
    (:types a b c)
    (:predicates (p ?x - (either a b)))
    (:action go :parameters (?x - (either a b)) :precondition (p ?x) :effect (not (p ?x)))))",
                               "e.pddl");
  ASSERT_EQ(d.actions[0].variables[0].types.size(), 2u);
  const Problem p = parseProblem(
      "(define (problem q) (:domain e) (:objects a1 - a b1 - b c1 - c) (:init (p a1) (p b1)) "
      "(:goal (and)))",
      d);
  const LiftedModel m(d, p);
  const auto s = m.initialState();
  EXPECT_TRUE(m.isApplicable(s, 0, {*p.findObject("a1")}));
  EXPECT_TRUE(m.isApplicable(s, 0, {*p.findObject("b1")}));
  EXPECT_FALSE(m.isApplicable(s, 0, {*p.findObject("c1")}));  // wrong type
}

TEST(PddlParser, NegativePreconditionsAndEquality) {
  const Domain d = parseDomain(kDomain, "test.pddl");
  const Problem p = parseProblem(kProblem, d);
  const LiftedModel m(d, p);
  const auto s = m.initialState();
  const int move = *d.findAction("move");
  const int x = *p.findObject("x");
  const int table = *p.findObject("table");
  const int b1 = *p.findObject("b1");
  const int shelf = *p.findObject("shelf");
  EXPECT_TRUE(m.isApplicable(s, move, {x, table, b1}));
  EXPECT_FALSE(m.isApplicable(s, move, {x, table, table}));  // (not (= ?from ?to))
  EXPECT_FALSE(m.isApplicable(s, move, {x, table, shelf}));  // shelf not clear
  // set-holder needs the holder to differ: (not (= (holder ?t) ?p))
  const int set_holder = *d.findAction("set-holder");
  EXPECT_FALSE(m.isApplicable(s, set_holder, {x, table}));
  EXPECT_TRUE(m.isApplicable(s, set_holder, {x, shelf}));
}

TEST(PddlParser, ExistentialAndUniversalPreconditions) {
  const Domain d = parseDomain(kDomain, "test.pddl");
  const Problem p = parseProblem(kProblem, d);
  const LiftedModel m(d, p);
  const auto s = m.initialState();
  const int paint = *d.findAction("paint-all");
  const int check = *d.findAction("empty-check");
  EXPECT_TRUE(m.isApplicable(s, paint, {*p.findObject("shelf")}));   // y is on the shelf
  EXPECT_FALSE(m.isApplicable(s, paint, {*p.findObject("b1")}));     // nothing on b1
  EXPECT_FALSE(m.isApplicable(s, check, {*p.findObject("shelf")}));  // not empty
  EXPECT_TRUE(m.isApplicable(s, check, {*p.findObject("b1")}));
}

TEST(PddlParser, ConditionalUniversalEffects) {
  const Domain d = parseDomain(kDomain, "test.pddl");
  const Problem p = parseProblem(kProblem, d);
  const LiftedModel m(d, p);
  const auto s = m.apply(m.initialState(), *d.findAction("paint-all"), {*p.findObject("shelf")});
  const int red = *d.findPredicate("red");
  EXPECT_EQ(s.count({red, {*p.findObject("y")}}), 1u);  // on the shelf: painted
  EXPECT_EQ(s.count({red, {*p.findObject("x")}}), 0u);  // on the table: not painted
}

TEST(PddlParser, ActionCosts) {
  const Domain d = parseDomain(kDomain, "test.pddl");
  const Problem p = parseProblem(kProblem, d);
  EXPECT_TRUE(p.minimize_total_cost);
  const LiftedModel m(d, p);
  const int move = *d.findAction("move");
  EXPECT_DOUBLE_EQ(m.cost(move, {*p.findObject("x"), *p.findObject("table"), *p.findObject("b1")}),
                   3.0);
  EXPECT_DOUBLE_EQ(m.cost(move, {*p.findObject("y"), *p.findObject("shelf"), *p.findObject("b1")}),
                   5.0);
  EXPECT_DOUBLE_EQ(m.cost(*d.findAction("paint-all"), {*p.findObject("shelf")}), 2.0);
  EXPECT_DOUBLE_EQ(
      m.cost(*d.findAction("set-holder"), {*p.findObject("x"), *p.findObject("shelf")}), 0.0);
}

TEST(PddlParser, ObjectFluentsCompileToAtomsAndAssign) {
  const Domain d = parseDomain(kDomain, "test.pddl");
  const Problem p = parseProblem(kProblem, d);
  const int holder = *d.findPredicate("holder");
  const int x = *p.findObject("x");
  const int y = *p.findObject("y");
  const int table = *p.findObject("table");
  const int shelf = *p.findObject("shelf");
  // (= (holder x) table) in :init is the atom (holder x table)
  const LiftedModel m(d, p);
  auto s = m.initialState();
  EXPECT_EQ(s.count({holder, {x, table}}), 1u);
  // assign replaces the value: exactly one holder atom for x afterwards
  s = m.apply(s, *d.findAction("set-holder"), {x, shelf});
  EXPECT_EQ(s.count({holder, {x, table}}), 0u);
  EXPECT_EQ(s.count({holder, {x, shelf}}), 1u);
  // (= (holder ?a) (holder ?b)) with two function terms; now both on the shelf
  const int copy = *d.findAction("copy-holder");
  EXPECT_TRUE(m.isApplicable(s, copy, {x, y}));
  EXPECT_FALSE(m.isApplicable(m.initialState(), copy, {x, y}));
  // (assign (holder ?a) (holder ?b)) copies the value
  auto s2 = m.apply(m.initialState(), *d.findAction("set-holder"), {y, table});
  s2 = m.apply(s2, *d.findAction("set-holder"), {x, shelf});
  s2 = m.apply(s2, *d.findAction("set-holder"), {y, *p.findObject("b1")});
  EXPECT_FALSE(m.isApplicable(s2, copy, {x, y}));
  const auto& a = d.actions[static_cast<std::size_t>(copy)];
  ASSERT_EQ(a.effects.size(), 1u);
  EXPECT_EQ(a.effects[0].kind, Effect::Kind::Assign);
  EXPECT_EQ(a.effects[0].forall_variables.size(), 1u);  // the value of (holder ?b)
}

TEST(PddlParser, CaseInsensitiveAndComments) {
  const Domain d = parseDomain(
      "; comment\n(DEFINE (Domain C) ; another\n (:Predicates (P ?x)) (:action A :parameters (?x) "
      ":precondition (P ?x) :effect (not (p ?x))))",
      "c.pddl");
  EXPECT_EQ(d.name, "c");
  EXPECT_TRUE(d.findPredicate("p"));
}

// ---------------------------------------------------------------- constructs of the IPC domains

TEST(PddlParser, QuestionMarkStartsAToken) {
  // zenotravel writes `(aircraft?a)`
  const Domain d = parseDomain(
      "(define (domain z) (:predicates (aircraft?a) (at ?a?c))\n"
      " (:action fly :parameters (?a?c) :precondition (aircraft?a) :effect (at?a ?c)))",
      "z.pddl");
  ASSERT_TRUE(d.findPredicate("aircraft"));
  EXPECT_EQ(d.predicates[static_cast<std::size_t>(*d.findPredicate("aircraft"))].parameters.size(),
            1U);
  EXPECT_EQ(d.predicates[static_cast<std::size_t>(*d.findPredicate("at"))].parameters.size(), 2U);
  EXPECT_EQ(d.actions[0].num_parameters, 2);
  EXPECT_EQ(d.actions[0].variables[1].name, "?c");
}

TEST(PddlParser, DuplicateNamesInPredicateDeclarations) {
  // logistics declares `(in ?obj ?obj)`: only the arity counts
  const Domain d = parseDomain(
      "(define (domain l) (:predicates (in ?obj ?obj) (at ?x ?x ?y))\n"
      " (:action a :parameters (?p ?q) :precondition (in ?p ?q) :effect (at ?p ?p ?q)))",
      "l.pddl");
  EXPECT_EQ(d.predicates[0].parameters.size(), 2U);
  EXPECT_EQ(d.predicates[1].parameters.size(), 3U);
}

TEST(PddlParser, NestedQuantifiersConditionsAndImply) {
  const Domain d = parseDomain(R"((define (domain n)
  (:requirements :adl)
  (:types t)
  (:predicates (p ?x - t) (q ?x ?y - t) (r ?x - t))
  (:action a :parameters (?x - t)
    :precondition (and (imply (p ?x) (exists (?y - t) (forall (?z - t) (or (q ?y ?z) (r ?z))))))
    :effect (forall (?y - t) (when (p ?y) (forall (?z - t) (when (q ?y ?z) (and (r ?z) (not (p ?y))))))))))",
                               "n.pddl");
  const Action& a = d.actions[0];
  EXPECT_EQ(a.precondition.kind, Formula::Kind::And);
  EXPECT_EQ(a.precondition.children[0].kind, Formula::Kind::Imply);
  ASSERT_EQ(a.effects.size(), 2U);
  // both effects sit under the two foralls and both conditions
  for (const Effect& e : a.effects) {
    EXPECT_EQ(e.forall_variables.size(), 2U);
    EXPECT_EQ(e.condition.kind, Formula::Kind::And);
    EXPECT_EQ(e.condition.children.size(), 2U);
  }
  EXPECT_EQ(a.effects[0].kind, Effect::Kind::Add);
  EXPECT_EQ(a.effects[1].kind, Effect::Kind::Delete);
}

const char* kDerivedDomain = R"((define (domain dp)
  (:requirements :adl :derived-predicates)
  (:types node)
  (:predicates (edge ?x ?y - node) (open ?x - node) (reach ?x ?y - node) (cut ?x - node)
               (isolated ?x - node))
  (:derived (reach ?x ?y - node) (or (and (edge ?x ?y) (open ?y))
                                     (exists (?z - node) (and (reach ?x ?z) (reach ?z ?y)))))
  (:derived (isolated ?x) (forall (?y - node) (not (reach ?x ?y))))
  (:action close :parameters (?x - node) :precondition (open ?x)
    :effect (not (open ?x))))
)";

TEST(PddlParser, DerivedPredicatesAreStratified) {
  const Domain d = parseDomain(kDerivedDomain, "dp.pddl");
  ASSERT_EQ(d.axioms.size(), 2U);
  const Predicate& reach = d.predicates[static_cast<std::size_t>(*d.findPredicate("reach"))];
  const Predicate& isolated = d.predicates[static_cast<std::size_t>(*d.findPredicate("isolated"))];
  EXPECT_TRUE(reach.is_derived);
  EXPECT_TRUE(isolated.is_derived);
  EXPECT_FALSE(d.predicates[0].is_derived);
  // isolated uses reach negatively: a later stratum
  EXPECT_EQ(reach.stratum, 1);
  EXPECT_EQ(isolated.stratum, 2);
  EXPECT_EQ(d.axioms[0].num_parameters, 2);
  EXPECT_EQ(d.axioms[0].body.kind, Formula::Kind::Or);
  // the untyped head variable takes the declared type
  EXPECT_EQ(d.axioms[1].variables[0].types, std::vector<int>{*d.findType("node")});
}

TEST(PddlParser, ActionCostsMayBeStaticFunctions) {
  const Domain d = parseDomain(R"((define (domain c) (:requirements :action-costs)
  (:predicates (at ?x)) (:functions (road ?x ?y) (total-cost))
  (:action go :parameters (?x ?y) :precondition (at ?x)
    :effect (and (not (at ?x)) (at ?y) (increase (total-cost) (road ?x ?y))))))",
                               "c.pddl");
  const Problem p = parseProblem(
      "(define (problem q) (:domain c) (:objects a b) (:init (at a) (= (road a b) 2.5)"
      " (= (total-cost) 0)) (:goal (at b)) (:metric minimize (total-cost)))",
      d, "q.pddl");
  ASSERT_EQ(p.numeric_init.size(), 2U);
  EXPECT_DOUBLE_EQ(
      actionCost(d, p, d.actions[0],
                 [&](const Term& t) { return t.isVariable() ? (t.index == 0 ? 0 : 1) : t.index; }),
      2.5);
}

// ---------------------------------------------------------------- errors

std::string errorOf(const std::string& domain_text, const std::string& problem_text = "") {
  try {
    const Domain d = parseDomain(domain_text, "domestic.pddl");
    if (!problem_text.empty()) parseProblem(problem_text, d, "problem.pddl");
  } catch (const PddlError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PddlParserErrors, UnknownPredicateNamesFileLineColumn) {
  const std::string text =
      "(define (domain d)\n"                      // 1
      "  (:predicates (on ?x ?y))\n"              // 2
      "  (:action a :parameters (?x ?y)\n"        // 3
      "    :precondition (and (on ?x ?y)\n"       // 4
      "                       (on-top ?x ?y))\n"  // 5: '(' at column 24, name at 25
      "    :effect (not (on ?x ?y))))\n";
  EXPECT_EQ(errorOf(text), "domestic.pddl:5:25: unknown predicate 'on-top'");
}

TEST(PddlParserErrors, Messages) {
  EXPECT_EQ(errorOf("(define (domain d)\n (:types a - b)\n (:predicates (p ?x - c)))"),
            "domestic.pddl:3:23: unknown type 'c'");
  EXPECT_EQ(errorOf("(define (domain d)\n (:predicates (p ?x))\n (:action a :parameters (?x)\n"
                    "  :precondition (p ?x ?x) :effect (p ?x)))"),
            "domestic.pddl:4:17: 'p' expects 1 argument, given 2");
  EXPECT_EQ(errorOf("(define (domain d)\n (:predicates (p ?x))\n (:action a :parameters (?x)\n"
                    "  :precondition (p ?y) :effect (p ?x)))"),
            "domestic.pddl:4:20: unknown variable '?y'");
  EXPECT_EQ(errorOf("(define (domain d)\n  (:requirements :durative-actions))"),
            "domestic.pddl:2:18: unsupported requirement ':durative-actions'");
  EXPECT_EQ(errorOf("(define (domain d)\n  (:predicates (p ?x))"),
            "domestic.pddl:1:1: unbalanced '(': missing ')'");
  EXPECT_EQ(errorOf("(define (domain d) (:predicates (p ?x)))\n)"),
            "domestic.pddl:2:1: unexpected text after the closing ')'");
  EXPECT_EQ(
      errorOf("(define (domain d)\n (:functions (f ?x) - object)\n (:action a :parameters (?x)\n"
              "  :effect (f ?x)))"),
      "domestic.pddl:4:12: function 'f' must be changed with 'assign'");
}

TEST(PddlParserErrors, ProblemErrors) {
  const std::string domain = "(define (domain d) (:types t) (:predicates (p ?x - t)))";
  EXPECT_EQ(errorOf(domain, "(define (problem q) (:domain other) (:goal (and)))"),
            "problem.pddl:1:30: problem is for domain 'other', not 'd'");
  EXPECT_EQ(errorOf(domain,
                    "(define (problem q) (:domain d)\n (:objects a - t)\n (:init (p b))\n"
                    " (:goal (p a)))"),
            "problem.pddl:3:12: unknown object or constant 'b'");
  EXPECT_EQ(errorOf(domain, "(define (problem q) (:domain d) (:objects a - t))"),
            "problem.pddl:1:1: problem has no :goal");
  EXPECT_EQ(errorOf(domain, "(define (problem q) (:domain d)\n (:objects a - u) (:goal (and)))"),
            "problem.pddl:2:16: unknown type 'u'");
}

TEST(PddlParserErrors, DerivedPredicateErrors) {
  const std::string head =
      "(define (domain d) (:requirements :derived-predicates)\n (:predicates (p ?x) (q ?x))\n";
  EXPECT_EQ(errorOf(head + " (:derived (p ?x) (not (p ?x))))"),
            "domestic.pddl:1:1: the derived predicates are not stratified: 'p' depends "
            "negatively on itself");
  EXPECT_EQ(errorOf(head + " (:derived (r ?x) (q ?x)))"),
            "domestic.pddl:3:13: derived predicate 'r' is not declared in :predicates");
  EXPECT_EQ(errorOf(head + " (:derived (p ?x ?y) (q ?x)))"),
            "domestic.pddl:3:12: 'p' is declared with 1 arguments, the rule has 2");
  EXPECT_EQ(
      errorOf(head + " (:derived (p ?x) (q ?x))\n (:action a :parameters (?x) :effect (p ?x)))"),
      "domestic.pddl:1:1: action 'a' changes the derived predicate 'p'");
  EXPECT_EQ(errorOf(head + " (:derived (p ?x) (q ?x)))",
                    "(define (problem r) (:domain d) (:objects a)\n (:init (p a)) (:goal (q a)))"),
            "problem.pddl:2:10: derived predicate 'p' cannot be set in :init");
  EXPECT_EQ(errorOf("(define (domain d)\n (:durative-action a))"),
            "domestic.pddl:2:3: ':durative-action' (temporal planning) is not supported");
}

TEST(PddlParserErrors, DeepNestingIsAMessageNotACrash) {
  // 10^5 '(' used to overflow the stack (issue 13)
  const std::string deep = "(define (domain d)\n (:predicates (p))\n (:action a :precondition " +
                           std::string(100000, '(') + "))";
  EXPECT_EQ(errorOf(deep), "domestic.pddl:3:1025: nesting deeper than 1000 levels");
  const std::string domain = "(define (domain d) (:predicates (p)))";
  EXPECT_EQ(errorOf(domain, "(define (problem q) (:domain d) (:goal " + std::string(100000, '(')),
            "problem.pddl:1:1038: nesting deeper than 1000 levels");
}

TEST(PddlParserErrors, NonFiniteOrNegativeCostsAreBadInput) {
  const auto domain_with_cost = [](const std::string& cost) {
    return "(define (domain d) (:requirements :action-costs)\n (:predicates (p))\n"
           " (:functions (total-cost))\n"
           " (:action a :effect (and (p) (increase (total-cost) " +
           cost + "))))";
  };
  EXPECT_EQ(errorOf(domain_with_cost("nan")),
            "domestic.pddl:4:53: action costs must be finite, found 'nan'");
  EXPECT_EQ(errorOf(domain_with_cost("inf")),
            "domestic.pddl:4:53: action costs must be finite, found 'inf'");
  EXPECT_EQ(errorOf(domain_with_cost("1e309")),
            "domestic.pddl:4:53: expected a number, found '1e309'");
  EXPECT_EQ(errorOf(domain_with_cost("-1")),
            "domestic.pddl:4:53: action costs must be non-negative, found '-1'");
  EXPECT_EQ(errorOf(domain_with_cost("2x")), "domestic.pddl:4:53: expected a number, found '2x'");
  const std::string domain =
      "(define (domain d) (:requirements :action-costs) (:predicates (p ?x))\n"
      " (:functions (c ?x) (total-cost))\n"
      " (:action a :parameters (?x) :effect (and (p ?x) (increase (total-cost) (c ?x)))))";
  EXPECT_EQ(errorOf(domain,
                    "(define (problem q) (:domain d) (:objects o)\n"
                    " (:init (= (c o) NaN)) (:goal (p o)))"),
            "problem.pddl:2:18: action costs must be finite, found 'nan'");
}

TEST(PddlParserErrors, MessagesNameThePathAsGiven) {
  const auto dir = std::filesystem::temp_directory_path() / "mobimo_pddl_parser_test";
  std::filesystem::create_directories(dir / "sub");
  const auto file = dir / "sub" / "bad.pddl";
  {
    std::ofstream out(file);
    out << "(define (domain d)\n (:predicates (p))\n (:action a :effect (q)))";
  }
  try {
    loadDomain(file);
    FAIL() << "expected an error";
  } catch (const PddlError& e) {
    EXPECT_EQ(std::string(e.what()), file.string() + ":3:22: unknown predicate 'q'");
  }
  try {
    loadDomain(dir / "missing.pddl");
    FAIL() << "expected an error";
  } catch (const PddlError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "missing.pddl").string()), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST(PddlParserErrors, FileErrorCarriesLocation) {
  try {
    parseDomain("(define (domain d) (:predicates (p)) (:action a :effect (q)))", "x.pddl");
    FAIL() << "expected an error";
  } catch (const PddlError& e) {
    EXPECT_EQ(e.file(), "x.pddl");
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.column(), 58);
    EXPECT_EQ(e.message(), "unknown predicate 'q'");
  }
}

}  // namespace
}  // namespace mobimo::assist

// Found by fuzz_pddl_domain: a parent type first named in a `- (either ...)` of :types used to be
// added while the child's parent list was held by reference (a use after free, visible under
// AddressSanitizer). The file's later sections are bad input: one PddlError, no crash.
TEST(PddlParserErrors, FuzzedDomainWhoseTypesGrowWhileReferenced) {
  const std::string path = std::string(MOBIMO_SOURCE_DIR) +
                           "/tests/assist/data/pddl_domain_types_grow_while_referenced.pddl";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;  // a file of this repository: missing is a failure
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THROW((void)mobimo::assist::parseDomain(text, "fuzzed.pddl"), mobimo::assist::PddlError);
}

// The replay debugger's expression language (replay/expression.hpp): its
// grammar and precedence, paths and value names through the context, unknown
// values, and errors that name the column.

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "locoman/core/error.hpp"
#include "locoman/replay/expression.hpp"

namespace locoman::replay {
namespace {

/// Fields "in.x", "in.y", "out.status" (an enum: ok 0, failed 3) and "state.list[0]" (no value now).
ExpressionContext context() {
  ExpressionContext c;
  c.resolve = [](const std::string& p) -> std::string {
    for (const char* f : {"in.x", "in.y", "out.status", "state.list[0]"})
      if (p == f || "in." + p == f || "out." + p == f || "state." + p == f) return f;
    return {};
  };
  c.name_value = [](const std::string& full, const std::string& name, double& v) {
    if (full != "out.status") return false;
    if (name == "ok") v = 0;
    else if (name == "failed") v = 3;
    else return false;
    return true;
  };
  return c;
}

const std::map<std::string, double> kValues = {{"in.x", 0.5}, {"in.y", -2.0}, {"out.status", 3}};

/// The value, or "unknown".
std::string eval(const std::string& text) {
  const Expression e = Expression::parse(text, context());
  double v = 0.0;
  const bool known = e.evaluate(
      [](const std::string& p, double& x) {
        const auto it = kValues.find(p);
        if (it == kValues.end()) return false;
        x = it->second;
        return true;
      },
      v);
  if (!known) return "unknown";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string error(const std::string& text) {
  try {
    Expression::parse(text, context());
  } catch (const Error& e) {
    return e.what();
  }
  return "(parsed)";
}

TEST(ReplayExpression, PrecedenceAndArithmetic) {
  EXPECT_EQ(eval("1 + 2 * 3"), "7");
  EXPECT_EQ(eval("(1 + 2) * 3"), "9");
  EXPECT_EQ(eval("8 / 4 / 2"), "1");  // left to right
  EXPECT_EQ(eval("10 - 4 - 3"), "3");
  EXPECT_EQ(eval("-(1 - 3) * 2"), "4");
  EXPECT_EQ(eval("--2"), "2");
  EXPECT_EQ(eval("abs(-2.5) + abs(1.5)"), "4");
  EXPECT_EQ(eval("1e-3 * 1000"), "1");
  EXPECT_EQ(eval(".5 == 0.5"), "1");
}

TEST(ReplayExpression, LogicAndComparisons) {
  EXPECT_EQ(eval("1 < 2 && 2 <= 2 && 3 > 2 && 3 >= 3 && 1 == 1 && 1 != 2"), "1");
  EXPECT_EQ(eval("1 > 2 || 2 > 3"), "0");
  EXPECT_EQ(eval("1 > 2 || 2 < 3 && 0"), "0");   // && binds tighter than ||
  EXPECT_EQ(eval("1 < 2 || 2 < 3 && 0"), "1");
  EXPECT_EQ(eval("!(1 > 2) && !0"), "1");
  EXPECT_EQ(eval("!1 + 1"), "0");  // ! applies to the comparison below it: !(1 + 1)
  EXPECT_EQ(eval("true && !false"), "1");
  EXPECT_EQ(eval("1 + 1 > 1"), "1");  // arithmetic before comparison
}

TEST(ReplayExpression, PathsShortFormsAndNames) {
  EXPECT_EQ(eval("x * 4 + in.y"), "0");
  EXPECT_EQ(eval("abs(y) > 1.5 && x < 1"), "1");
  EXPECT_EQ(eval("status == failed"), "1");
  EXPECT_EQ(eval("failed == status"), "1");  // a name on either side
  EXPECT_EQ(eval("status != ok"), "1");
  const Expression e = Expression::parse("abs(y)>1.5&&(x<1||status==failed)", context());
  EXPECT_EQ(e.text(), "abs(in.y) > 1.5 && (in.x < 1 || out.status == failed)");
  EXPECT_EQ(e.paths(), (std::vector<std::string>{"in.y", "in.x", "out.status"}));
}

TEST(ReplayExpression, APathWithNoValueMakesItUnknown) {
  EXPECT_EQ(eval("list[0] > 1"), "unknown");
  EXPECT_EQ(eval("x > 0 || list[0] > 1"), "unknown");
}

TEST(ReplayExpression, ErrorsNameTheColumn) {
  EXPECT_EQ(error(""), "an expression is missing at column 1");
  EXPECT_EQ(error("x > "), "the expression ends where a value is expected at column 5");
  EXPECT_EQ(error("x = 1"), "'=' is no operator at column 3 (equality is '==')");
  EXPECT_EQ(error("x > 1 & y < 2"), "'&' is no operator at column 7 (and is '&&')");
  EXPECT_EQ(error("x > 1 | y < 2"), "'|' is no operator at column 7 (or is '||')");
  EXPECT_EQ(error("(x > 1"), "expected ')' at column 7 (to close the '(' at column 1)");
  EXPECT_EQ(error("abs(x > 1"), "expected ')' at column 10 (to close abs( at column 4)");
  EXPECT_EQ(error("x > 1 2"), "unexpected '2' at column 7");
  EXPECT_EQ(error("x > )"), "unexpected ')' at column 5 (a value is expected)");
  EXPECT_EQ(error("pich > 0.3"), "no field 'pich' at column 1");
  EXPECT_EQ(error("x > 0 && nosuch"), "no field 'nosuch' at column 10");
  EXPECT_EQ(error("status == fell_over"), "cannot read 'fell_over' as a value of out.status at column 11");
  EXPECT_EQ(error("x > 1 # y"), "unexpected '#' at column 7");
  EXPECT_EQ(error("x > 3abc"), "'3a...' is not a number at column 5");
}

}  // namespace
}  // namespace locoman::replay

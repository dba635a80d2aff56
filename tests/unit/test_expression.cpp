// Expressions of case files (muParser): values, messages naming key and position, independent
// copies.
#include "cases/expression.hpp"
#include "io/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

namespace sph::cases {
namespace {

const ExpressionContext kPlane{"case.toml", 2, false, {{"A", 0.05}, {"L", 2.0}}};
const ExpressionContext kPlaneTime{"case.toml", 2, true, {}};

// The message of compiling `text` in `ctx` under `key`, or "" when it compiles.
std::string error_of(const std::string& text, const ExpressionContext& ctx = kPlane,
                     const std::string& key = "initial.velocity[1]") {
  try {
    ScalarExpression e(text, ctx, key);
  } catch (const io::CaseError& e) {
    return e.what();
  }
  return {};
}

#define EXPECT_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << (msg)

TEST(Expression, EvaluatesInTheCoordinatesWithConstants) {
  const ScalarExpression e("-sin(pi*x)*cos(pi*y) + A", kPlane, "k");
  EXPECT_NEAR(e(0.5, 0.0), -1.0 + 0.05, 1e-15);
  EXPECT_NEAR(e(Vec<2>(0.25, 1.0 / 3.0)),
              -std::sin(std::numbers::pi * 0.25) * std::cos(std::numbers::pi / 3.0) + 0.05, 1e-15);
  const ScalarExpression c("e^2 + L + 1e-3", kPlane, "k");
  EXPECT_DOUBLE_EQ(c(0.0), std::exp(2.0) + 2.0 + 1e-3);
  const ScalarExpression t("x + 10*t", kPlaneTime, "k");
  EXPECT_DOUBLE_EQ(t(Vec<2>(1.0, 0.0), 0.5), 6.0);
  const ScalarExpression m("min(x, y) + max(x, 3) + atan2(1, 1) + abs(-2) + sqrt(4)", kPlane, "k");
  EXPECT_DOUBLE_EQ(m(1.0, 2.0), 1.0 + 3.0 + std::numbers::pi / 4 + 2.0 + 2.0);
}

TEST(Expression, ComparisonsAreRegions) {
  const ScalarExpression r("y > 0.5 + A*cos(2*pi*x)", kPlane, "fluid2.region");
  EXPECT_GT(r(0.0, 0.6), 0.0);
  EXPECT_LE(r(0.0, 0.54), 0.0);
  EXPECT_GT(r(0.5, 0.46), 0.0);  // the trough of the wave
  const ScalarExpression b("x < 0.5 || x >= 0.508", ExpressionContext{"f", 1}, "particles.region");
  EXPECT_GT(b(0.4999), 0.0);
  EXPECT_LE(b(0.5), 0.0);
  EXPECT_LE(b(0.507), 0.0);
  EXPECT_GT(b(0.508), 0.0);
  const ScalarExpression c("x < 1 && y < 1 ? 2 : -1", kPlane, "k");
  EXPECT_EQ(c(0.5, 0.5), 2.0);
  EXPECT_EQ(c(0.5, 1.5), -1.0);
}

TEST(Expression, SyntaxErrorNamesFileKeyAndPosition) {
  EXPECT_EQ(error_of("sin(x)**2"),
            "case.toml: key 'initial.velocity[1]': unexpected operator \"*\" at position 7 in "
            "\"sin(x)**2\"");
  EXPECT_HAS(error_of("sin(x"), "missing parenthesis at position 5 in \"sin(x\"");
  EXPECT_HAS(error_of("3)"), "unexpected parenthesis \")\" at position 1");
  EXPECT_HAS(error_of("x y"), "at position 2");
  EXPECT_HAS(error_of("1.5.3"), "at position 3");
  EXPECT_HAS(error_of(""), "the expression is empty");
  EXPECT_HAS(error_of("sin(1, 2)"), "too many parameters for function \"sin\"");
  // One value: a comma belongs to function arguments only.
  EXPECT_HAS(error_of("1, 2"), "unexpected \",\" at position 1");
  // An assignment would change a coordinate: refused.
  EXPECT_HAS(error_of("x = 2"), "assignment \"=\" at position 2 is not allowed");
  EXPECT_HAS(error_of("x += 2"), "assignment \"+=\" at position 2");
  EXPECT_EQ(error_of("x == 2 || x <= 1 || x >= 3 || x != 4"), "");
}

TEST(Expression, UnknownNamesAreErrors) {
  const std::string m = error_of("2*foo + x");
  EXPECT_HAS(m, "case.toml: key 'initial.velocity[1]': unknown name \"foo\" at position 2");
  EXPECT_HAS(m, "(known: x, y; constants pi, e, A, L)");
  EXPECT_HAS(m, "in \"2*foo + x\"");
  // No t where the key has no time, no z in a 2-D case, no muParser built-in constants.
  EXPECT_HAS(error_of("x + t"), "unknown name \"t\" at position 4");
  EXPECT_EQ(error_of("x + t", kPlaneTime), "");
  EXPECT_HAS(error_of("z"), "unknown name \"z\" at position 0");
  EXPECT_HAS(error_of("_pi"), "unknown name \"_pi\"");
  EXPECT_HAS(error_of("fmod(x, 2)"), "unknown name \"fmod\"");
  EXPECT_HAS(error_of("y", ExpressionContext{"f", 1}), "(known: x; constants pi, e)");
}

TEST(Expression, CopiesHaveTheirOwnParser) {
  auto a = std::make_unique<ScalarExpression>("x + 2*y", kPlane, "k");
  ScalarExpression b(*a);
  EXPECT_EQ((*a)(1.0, 1.0), 3.0);
  EXPECT_EQ(b(10.0, 0.0), 10.0);
  EXPECT_EQ((*a)(0.0, 0.0), 0.0);  // evaluating b did not move a's variables
  ScalarExpression c("0", kPlane, "k");
  c = *a;
  a.reset();  // the copies do not refer to the original's variables
  EXPECT_EQ(b(1.0, 2.0), 5.0);
  EXPECT_EQ(c(2.0, 2.0), 6.0);
  ScalarExpression d(std::move(c));
  EXPECT_EQ(d(1.0, 0.0), 1.0);
  EXPECT_EQ(d.text(), "x + 2*y");
}

TEST(Expression, VectorExpressionIsAVectorField) {
  VectorField<2> f = VectorExpression<2>({"-sin(pi*x)*cos(pi*y)", "t"}, kPlaneTime, "k");
  VectorField<2> g = f;  // std::function copies the expressions: independent parsers
  const Vec<2> u = f(Vec<2>(0.5, 0.0), 3.0);
  const Vec<2> v = g(Vec<2>(0.0, 0.0), 7.0);
  EXPECT_NEAR(u[0], -1.0, 1e-15);
  EXPECT_EQ(u[1], 3.0);
  EXPECT_EQ(v[0], -0.0);
  EXPECT_EQ(v[1], 7.0);
  EXPECT_EQ(f(Vec<2>(0.5, 0.0), 1.0)[1], 1.0);
}

TEST(Expression, VectorComponentsAreNamedAndCounted) {
  try {
    VectorExpression<2>({"0", "x**2"}, kPlane, "physics.body_force_field");
    ADD_FAILURE() << "no error";
  } catch (const io::CaseError& e) {
    EXPECT_HAS(std::string(e.what()),
               "case.toml: key 'physics.body_force_field[2]': unexpected operator \"*\" at "
               "position 2 in \"x**2\"");
  }
  try {
    VectorExpression<2>({"0", "0", "0"}, kPlane, "initial.velocity");
    ADD_FAILURE() << "no error";
  } catch (const io::CaseError& e) {
    EXPECT_HAS(std::string(e.what()),
               "case.toml: key 'initial.velocity': needs 2 expressions for a 2-D case (one per "
               "component), got 3");
  }
}

TEST(Expression, ConstantNamesAreChecked) {
  std::string bad;
  EXPECT_EQ(check_constant_names({{"A", 1.0}, {"L_2", 2.0}, {"_k", 3.0}}, bad), "");
  for (const std::string name : {"x", "t", "pi", "e", "sin", "max"}) {
    EXPECT_NE(check_constant_names({{"A", 1.0}, {name, 2.0}}, bad), "") << name;
    EXPECT_EQ(bad, name);
  }
}

}  // namespace
}  // namespace sph::cases

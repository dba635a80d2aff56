// Expressions of case files (muParser): regions, initial velocities, body forces and inlet
// profiles given as text in the coordinates x, y, z and the time t, e.g. "y > 0.5 + A*cos(2*pi*x)".
#pragma once

#include "sim/types.hpp"

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace sph::cases {

// Named scalar constants usable in expressions besides pi and e (the case's [constants] table).
using Constants = std::vector<std::pair<std::string, double>>;

// What an expression may use and where it comes from (for messages).
struct ExpressionContext {
  std::string origin;     // the case file, e.g. "cases/x.toml"
  int dimension = 3;      // the coordinates: x (1), x, y (2) or x, y, z (3)
  bool time = false;      // may it use t?
  Constants constants{};  // besides pi and e
};

// The names an expression of `ctx` may use: "x, y, t; constants pi, e, A".
std::string expression_names(const ExpressionContext& ctx);

// Checks the names of a [constants] table: identifiers that are not a coordinate, t, pi, e or a
// function of the expression language. Returns the reason for the first bad one ("" when fine)
// and its name in `bad`.
std::string check_constant_names(const Constants& constants, std::string& bad);

// One compiled scalar expression. Evaluation is not thread-safe (the parser keeps its variables),
// but a copy compiles the text anew and so owns an independent parser; a move keeps the parser.
class ScalarExpression {
 public:
  // Compiles `text`; throws io::CaseError "<origin>: key '<key>': <reason> at position N in
  // "<text>"" on a syntax error, an unknown name, an assignment or more than one value.
  ScalarExpression(std::string text, const ExpressionContext& ctx, std::string key);
  ScalarExpression(const ScalarExpression& other);
  ScalarExpression& operator=(const ScalarExpression& other);
  ScalarExpression(ScalarExpression&& other) noexcept;
  ScalarExpression& operator=(ScalarExpression&& other) noexcept;
  ~ScalarExpression();

  // The value at (x, y, z, t); coordinates beyond the dimension and t (when not allowed) are
  // ignored.
  double operator()(double x, double y = 0.0, double z = 0.0, double t = 0.0) const;
  template <int D>
  double operator()(const Vec<D>& r, double t = 0.0) const {
    if constexpr (D == 1) {
      return (*this)(r[0], 0.0, 0.0, t);
    } else if constexpr (D == 2) {
      return (*this)(r[0], r[1], 0.0, t);
    } else {
      return (*this)(r[0], r[1], r[2], t);
    }
  }

  const std::string& text() const;
  const std::string& key() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// D scalar expressions, one per component: a sph::VectorField<D> (VectorField<D> f = expr;).
template <int D>
class VectorExpression {
 public:
  // Compiles the D components; component k is named "<key>[k+1]" in messages. Throws
  // io::CaseError on a bad expression or when `texts` does not hold D of them.
  VectorExpression(const std::vector<std::string>& texts, const ExpressionContext& ctx,
                   const std::string& key);

  Vec<D> operator()(const Vec<D>& r, double t) const {
    Vec<D> v;
    for (int k = 0; k < D; ++k) v[k] = components_[static_cast<std::size_t>(k)](r, t);
    return v;
  }
  const ScalarExpression& component(int k) const {
    return components_[static_cast<std::size_t>(k)];
  }

 private:
  std::vector<ScalarExpression> components_;
};

}  // namespace sph::cases

// Expressions of case files: a thin wrapper over muParser with case-file error messages.
#include "expression.hpp"

#include "io/config.hpp"

#include <fmt/format.h>
#include <muParser.h>

#include <algorithm>
#include <cctype>
#include <numbers>

namespace sph::cases {
namespace {

constexpr const char* kCoordinates[3] = {"x", "y", "z"};

// `s` on one line with control bytes as '?', for messages.
std::string printable(const std::string& s) {
  std::string out;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    out += u < 0x20 || u == 0x7f ? '?' : c;
  }
  return out;
}

[[noreturn]] void fail(const ExpressionContext& ctx, const std::string& key,
                       const std::string& text, const std::string& why) {
  throw io::CaseError(
      fmt::format("{}: key '{}': {} in \"{}\"", ctx.origin, key, why, printable(text)));
}

bool is_name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// The position of a lone '=' (an assignment, which muParser would carry out: "x = 2" sets x), or
// -1. "==", "<=", ">=" and "!=" are comparisons.
long assignment_position(const std::string& text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '=') continue;
    if (i + 1 < text.size() && text[i + 1] == '=') {
      ++i;  // "=="
      continue;
    }
    const char prev = i > 0 ? text[i - 1] : ' ';
    if (prev == '<' || prev == '>' || prev == '!') continue;
    // "+=", "x=", "x = ": the operator begins at the '+' or at the '='.
    if (prev == '+' || prev == '-' || prev == '*' || prev == '/') return static_cast<long>(i - 1);
    return static_cast<long>(i);
  }
  return -1;
}

// The position of the first ',' outside parentheses, or -1.
long top_level_comma(const std::string& text) {
  int depth = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '(') ++depth;
    if (text[i] == ')') --depth;
    if (text[i] == ',' && depth <= 0) return static_cast<long>(i);
  }
  return -1;
}

// A muParser message in the case-file style: "unexpected operator "*" at position 7".
std::string describe(const mu::Parser::exception_type& e, const ExpressionContext& ctx,
                     const std::string& text) {
  const std::string token = e.GetToken();
  const int pos = e.GetPos();  // -1: none; may lie past the end (muParser appends a blank)
  const std::size_t at = pos < 0 ? 0 : std::min(static_cast<std::size_t>(pos), text.size());
  switch (e.GetCode()) {
    case mu::ecEMPTY_EXPRESSION:
      return "the expression is empty";
    case mu::ecUNASSIGNABLE_TOKEN:
      if (!token.empty() && !std::isdigit(static_cast<unsigned char>(token[0])) &&
          std::all_of(token.begin(), token.end(), is_name_char)) {
        return fmt::format("unknown name \"{}\" at position {} (known: {})", token, at,
                           expression_names(ctx));
      }
      break;
    default:
      break;
  }
  // muParser's own message without its position: ours is clamped to the end of the text.
  std::string msg = e.GetMsg();
  for (const std::string from : {" found at position", " at expression position", " at position"}) {
    const auto where = msg.find(from);
    if (where != std::string::npos) msg.erase(where);
  }
  while (!msg.empty() && (msg.back() == '.' || msg.back() == ' ')) msg.pop_back();
  if (!msg.empty()) msg[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(msg[0])));
  if (pos >= 0) msg += fmt::format(" at position {}", at);
  return printable(msg);
}

}  // namespace

std::string expression_names(const ExpressionContext& ctx) {
  std::string s;
  for (int k = 0; k < std::clamp(ctx.dimension, 1, 3); ++k)
    s += std::string(k ? ", " : "") + kCoordinates[k];
  if (ctx.time) s += ", t";
  s += "; constants pi, e";
  for (const auto& [name, value] : ctx.constants) s += ", " + name;
  return s;
}

std::string check_constant_names(const Constants& constants, std::string& bad) {
  const mu::Parser reference;
  for (const auto& [name, value] : constants) {
    bad = name;
    if (name == "x" || name == "y" || name == "z" || name == "t") {
      return fmt::format("'{}' is a coordinate or the time: pick another name", name);
    }
    if (name == "pi" || name == "e") return fmt::format("'{}' is a built-in constant", name);
    if (reference.GetFunDef().count(name)) {
      return fmt::format("'{}' is a function of the expressions: pick another name", name);
    }
    if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0])) ||
        !std::all_of(name.begin(), name.end(), is_name_char)) {
      return fmt::format("'{}' is not a name (a letter or '_', then letters, digits or '_')", name);
    }
  }
  bad.clear();
  return {};
}

struct ScalarExpression::Impl {
  std::string text, key;
  ExpressionContext ctx;
  std::array<double, 4> vars{};  // x, y, z, t: the parser holds their addresses
  mu::Parser parser;

  Impl(std::string text_, const ExpressionContext& ctx_, std::string key_)
      : text(std::move(text_)), key(std::move(key_)), ctx(ctx_) {
    const long assign = assignment_position(text);
    if (assign >= 0) {
      fail(ctx, key, text,
           fmt::format("assignment \"{}\" at position {} is not allowed (compare with ==)",
                       text.substr(static_cast<std::size_t>(assign),
                                   text[static_cast<std::size_t>(assign)] == '=' ? 1 : 2),
                       assign));
    }
    try {
      parser.ClearConst();
      parser.DefineConst("pi", std::numbers::pi);
      parser.DefineConst("e", std::numbers::e);
      for (const auto& [name, value] : ctx.constants) parser.DefineConst(name, value);
      for (int k = 0; k < std::clamp(ctx.dimension, 1, 3); ++k) {
        parser.DefineVar(kCoordinates[k], &vars[static_cast<std::size_t>(k)]);
      }
      if (ctx.time) parser.DefineVar("t", &vars[3]);
      parser.SetExpr(text);
      parser.Eval();  // parses now: errors belong to the case file, not to a later step
    } catch (const mu::Parser::exception_type& e) {
      fail(ctx, key, text, describe(e, ctx, text));
    }
    if (parser.GetNumResults() != 1) {
      fail(ctx, key, text,
           fmt::format("unexpected \",\" at position {} (an expression gives one value; commas "
                       "separate the arguments of functions)",
                       std::max(0L, top_level_comma(text))));
    }
  }
};

ScalarExpression::ScalarExpression(std::string text, const ExpressionContext& ctx, std::string key)
    : impl_(std::make_unique<Impl>(std::move(text), ctx, std::move(key))) {}

ScalarExpression::ScalarExpression(const ScalarExpression& other)
    : impl_(other.impl_
                ? std::make_unique<Impl>(other.impl_->text, other.impl_->ctx, other.impl_->key)
                : nullptr) {}

ScalarExpression& ScalarExpression::operator=(const ScalarExpression& other) {
  if (this != &other) ScalarExpression(other).impl_.swap(impl_);
  return *this;
}

ScalarExpression::ScalarExpression(ScalarExpression&& other) noexcept = default;
ScalarExpression& ScalarExpression::operator=(ScalarExpression&& other) noexcept = default;
ScalarExpression::~ScalarExpression() = default;

double ScalarExpression::operator()(double x, double y, double z, double t) const {
  impl_->vars = {x, y, z, t};
  try {
    return impl_->parser.Eval();
  } catch (const mu::Parser::exception_type& e) {
    fail(impl_->ctx, impl_->key, impl_->text, describe(e, impl_->ctx, impl_->text));
  }
}

const std::string& ScalarExpression::text() const { return impl_->text; }
const std::string& ScalarExpression::key() const { return impl_->key; }

template <int D>
VectorExpression<D>::VectorExpression(const std::vector<std::string>& texts,
                                      const ExpressionContext& ctx, const std::string& key) {
  if (texts.size() != static_cast<std::size_t>(D)) {
    throw io::CaseError(fmt::format(
        "{}: key '{}': needs {} expression{} for a {}-D case (one per component), got {}",
        ctx.origin, key, D, D > 1 ? "s" : "", D, texts.size()));
  }
  components_.reserve(texts.size());
  for (std::size_t k = 0; k < texts.size(); ++k) {
    components_.emplace_back(texts[k], ctx, fmt::format("{}[{}]", key, k + 1));
  }
}

template class VectorExpression<1>;
template class VectorExpression<2>;
template class VectorExpression<3>;

}  // namespace sph::cases

// Force-included into config.cpp in the fuzz build (-include): how toml++'s internal assertions
// behave there.
//
// toml++ 3.3.0 (Debian 12) asserts preconditions that malformed input can break, before it checks
// them and reports a syntax error: the table header "[{x]" trips
// `is_bare_key_character(*cp) || is_string_delimiter(*cp)` in parse_key(), and "lo = [0, }0]" trips
// `!is_value_terminator(*cp)` in parse_value(). Without NDEBUG these abort; with NDEBUG and clang
// they become __builtin_assume(false), undefined behaviour. Debian's shared library, which `sph`
// links, is built with NDEBUG by GCC 12, where the assumption is a no-op, so `sph` reports clean
// syntax errors (tests/badinput/table-header-bad-character.toml, array-bad-character.toml).
//
// By default the fuzz build does the same: assertions off, no assumptions (the fuzz target is
// compiled without NDEBUG, so TOML_ASSERT_ASSUME expands to TOML_ASSERT). Configure with
// -DSPH_FUZZ_TOML_ASSERTS=ON to have them abort instead, to look for problems inside toml++.
#pragma once

#include <cstdio>
#include <cstdlib>

#if SPH_FUZZ_TOML_ASSERTS
namespace sph_fuzz {
[[noreturn]] inline void toml_assert_failed(const char* expr, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: toml++ assertion failed: %s\n", file, line, expr);
  std::abort();
}
}  // namespace sph_fuzz
#define TOML_ASSERT(expr) \
  ((expr) ? static_cast<void>(0) : ::sph_fuzz::toml_assert_failed(#expr, __FILE__, __LINE__))
#else
#define TOML_ASSERT(expr) static_cast<void>(0)
#endif

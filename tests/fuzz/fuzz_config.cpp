// libFuzzer target for the case-file reader: any bytes given to io::Config::parse must either be
// accepted or refused with io::CaseError. Anything else (another exception, a crash, a hang, a
// sanitizer report) is a bug. Accepted input is also checked for a stable round trip: the resolved
// case (to_toml) must read back to the same resolved case. The same bytes are tried once more as a
// command-line override (--set) on a small valid case.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "cases/schema.hpp"
#include "io/config.hpp"

namespace {

const char* const kValidCase = R"(
[case]
name = "fuzz"
[domain]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
[particles]
spacing = 0.1
[fluid]
viscosity = 1.0
[time]
end = 1.0
)";

[[noreturn]] void bug(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_config: %s: %s\n", what, detail.c_str());
  std::fflush(stderr);
  std::abort();
}

// toml++ 3.3.0 (Debian 12) has undefined behaviour in is_non_ascii_horizontal_whitespace(): for
// most code points in U+00A1..U+049F, U+2EEE..U+32E7 and U+FB36..U+FEFE (Latin-1 letters such as
// 'é', Greek, Cyrillic, ...) it reaches __builtin_unreachable() instead of returning false. The
// parser asks when it looks for whitespace, e.g. after a value or at the start of the line that
// follows a line-ending backslash in a """multi-line string""". Debian's GCC-built library, which
// `sph` links, happens to return the right answer (checked: tests/badinput cases and a valid
// multi-line description with 'é' read correctly), but UBSan stops the fuzzer there at once.
// So that fuzzing can reach everything else, such code points are replaced by U+4E00, another
// non-ASCII character (not whitespace) that the function handles correctly.
bool hits_toml_ub(std::uint32_t c) {
  if (c < 0xA0 || c > 0xFEFF) return false;
  const std::uint64_t child = (c - 0xA0) / 0x3FA;
  if ((1ull << child) & 0x7FFFFFFFFFFFF75Eull) return false;
  if (c == 0xA0 || c == 0x3000 || c == 0xFEFF) return false;
  return child != 0x05 && child != 0x07;
}

std::string avoid_known_toml_ub(const std::string& in) {
  std::string out;
  out.reserve(in.size());
  const auto* p = reinterpret_cast<const unsigned char*>(in.data());
  const std::size_t n = in.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char b = p[i];
    std::size_t len = b < 0x80           ? 1
                      : (b >> 5) == 0x6  ? 2
                      : (b >> 4) == 0xE  ? 3
                      : (b >> 3) == 0x1E ? 4
                                         : 1;
    if (len > 1 && i + len <= n) {
      std::uint32_t c = b & (0x7F >> len);
      bool ok = true;
      for (std::size_t k = 1; k < len; ++k) {
        ok = ok && (p[i + k] & 0xC0) == 0x80;
        c = (c << 6) | (p[i + k] & 0x3F);
      }
      if (ok && hits_toml_ub(c)) {
        out += "\xE4\xB8\x80";  // U+4E00
        i += len;
        continue;
      }
      if (!ok) len = 1;
    } else {
      len = 1;
    }
    out.append(in, i, len);
    i += len;
  }
  return out;
}

// True when both configs hold the same value for every key of the schema.
bool same_values(const sph::io::Config& a, const sph::io::Config& b, const sph::io::Schema& schema,
                 std::string& which) {
  using sph::io::ValueType;
  for (const auto& k : schema.keys()) {
    bool same = true;
    if (!a.has(k.path) || !b.has(k.path)) {  // optional keys not given
      same = a.has(k.path) == b.has(k.path);
      if (!same) {
        which = k.path;
        return false;
      }
      continue;
    }
    switch (k.type) {
      case ValueType::Bool:
        same = a.get_bool(k.path) == b.get_bool(k.path);
        break;
      case ValueType::Int:
        same = a.get_int(k.path) == b.get_int(k.path);
        break;
      case ValueType::Float:
        same = a.get_float(k.path) == b.get_float(k.path);
        break;
      case ValueType::String:
        same = a.get_string(k.path) == b.get_string(k.path);
        break;
      case ValueType::FloatArray:
        same = a.get_array(k.path) == b.get_array(k.path);
        break;
      case ValueType::StringArray:
        same = a.get_strings(k.path) == b.get_strings(k.path);
        break;
    }
    if (!same) {
      which = k.path;
      return false;
    }
  }
  return true;
}

// Parses, and on success checks the round trip. CaseError is the expected refusal.
void try_parse(const std::string& text, const std::vector<std::string>& overrides) {
  const sph::io::Schema& schema = sph::cases::case_schema();
  std::optional<sph::io::Config> cfg;
  try {
    cfg = sph::io::Config::parse(text, "fuzz", schema, overrides);
  } catch (const sph::io::CaseError& e) {
    if (std::string(e.what()).empty()) bug("CaseError with an empty message", "");
    return;
  } catch (const std::exception& e) {
    bug("unexpected exception from Config::parse", e.what());
  } catch (...) {
    bug("unexpected non-std exception from Config::parse", "");
  }
  // The resolved case must itself be a valid case with the same values.
  const std::string resolved = cfg->to_toml();
  try {
    const sph::io::Config again = sph::io::Config::parse(resolved, "fuzz", schema);
    std::string which;
    if (!same_values(*cfg, again, schema, which)) {
      bug("the resolved case reads back differently", "key '" + which + "'\n" + resolved);
    }
  } catch (const sph::io::CaseError& e) {
    bug("the resolved case of accepted input is refused", std::string(e.what()) + "\n" + resolved);
  } catch (const std::exception& e) {
    bug("unexpected exception re-reading the resolved case", e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text =
      avoid_known_toml_ub(std::string(reinterpret_cast<const char*>(data), size));
  try_parse(text, {});
  if (size <= 512) try_parse(kValidCase, {text});  // the bytes as one --set key=value
  return 0;
}

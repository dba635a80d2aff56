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

// True when both configs hold the same value for every key of the schema.
bool same_values(const sph::io::Config& a, const sph::io::Config& b, const sph::io::Schema& schema,
                 std::string& which) {
  using sph::io::ValueType;
  for (const auto& k : schema.keys()) {
    bool same = true;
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
  const std::string text(reinterpret_cast<const char*>(data), size);
  try_parse(text, {});
  if (size <= 512) try_parse(kValidCase, {text});  // the bytes as one --set key=value
  return 0;
}

#include "types.hpp"

namespace sph {

const char* to_string(SideKind k) {
  switch (k) {
    case SideKind::NoSlip:
      return "no-slip";
    case SideKind::FreeSlip:
      return "free-slip";
    case SideKind::Periodic:
      return "periodic";
    case SideKind::Inlet:
      return "inlet";
    case SideKind::Outlet:
      return "outlet";
  }
  return "?";
}

}  // namespace sph

// A fixture for .ci/check-structure: a unit that includes one that includes it back, a friend and a
// long function. The check must fail on this tree.
#pragma once
#include "b.hpp"
class A {
  friend class B;
};

// Placeholder: implemented by the auxiliary-mesh work.
#include "aux_mesh.hpp"

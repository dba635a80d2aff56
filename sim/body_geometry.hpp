// The solid bodies on the auxiliary mesh (sim/aux_mesh.hpp MeshGeometry): cut-cell finite volumes
// from the bodies' signed distance. A face's aperture is its open fraction, the signed distance
// taken linear along the face between its two end corners (exact for a straight surface, second
// order in dx for a curved one); a cell's volume fraction is the area of the polygon its corners
// outside the bodies and the crossing points of its edges span (marching squares, 2-D; sampled on
// 8^D points in 1-D and 3-D). A cell without fluid (or a sliver, below 1 % of it) is Solid. The
// Poisson solver then carries no flux through the body (Neumann) and weighs each cut cell's
// equation by its volume fraction: the fluxes are taken at the face centres of the full faces (no
// interpolation to the centroid of the open part), which makes the scheme first order in the cut
// cells and leaves the solution first to second order overall (tests/unit/test_body_geometry.cpp
// measures it with a circular hole).
#pragma once

#include "aux_mesh.hpp"
#include "bodies.hpp"

namespace sph {

// The geometry of the bodies at their current poses on `mesh`.
template <int D>
MeshGeometry<D> body_geometry(const AuxMesh<D>& mesh, const Bodies<D>& bodies);

// The same for any signed distance (negative inside the solid), for tests.
template <int D, class Distance>
MeshGeometry<D> solid_geometry(const AuxMesh<D>& mesh, const Distance& distance);

}  // namespace sph

#include "body_geometry_impl.hpp"

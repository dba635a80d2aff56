// Analytic solutions of the paper's section 5.3 (Morris, Fox & Zhu 1997), plates at y = 0 and y =
// L. See cases/reference/README.md; the paper's eq. (5.2) has the sign of the steady part
// reversed.
#pragma once

namespace sph::cases {

// Start-up Couette flow: the plate y = L moves at v0 from t = 0, the fluid starts at rest.
double couette_velocity(double y, double t, double L, double nu, double v0);
// Start-up Poiseuille flow: body force f along +x from t = 0, both plates at rest.
double poiseuille_velocity(double y, double t, double L, double nu, double f);

}  // namespace sph::cases

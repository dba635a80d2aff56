// The particle system as a structure of arrays, and the read-only view handed to observers.
#pragma once

#include "types.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace sph {

template <int D>
struct Particles {
  std::vector<Vec<D>> r;            // positions
  std::vector<Vec<D>> u;            // velocities
  std::vector<double> m;            // masses
  std::vector<double> rho;          // densities (eq. 2.7, or number-density form)
  std::vector<double> p;            // pressures (physical pressure written to output)
  std::vector<std::int32_t> phase;  // fluid index, 0 for single-fluid scenes
  std::vector<std::int64_t> id;     // unique, stable identifiers

  std::size_t size() const { return r.size(); }

  // Renumbers the particles: particle i becomes the one that was order[i].
  void permute(const std::vector<std::int32_t>& order) {
    auto apply = [&](auto& v) {
      auto tmp = v;
      for (std::size_t i = 0; i < order.size(); ++i) v[i] = tmp[static_cast<std::size_t>(order[i])];
    };
    apply(r);
    apply(u);
    apply(m);
    apply(rho);
    apply(p);
    apply(phase);
    apply(id);
  }

  // Removes the particles whose keep flag is 0, keeping the others in order.
  void compact(const std::vector<char>& keep) {
    std::size_t w = 0;
    for (std::size_t a = 0; a < size(); ++a) {
      if (!keep[a]) continue;
      if (w != a) {
        r[w] = r[a];
        u[w] = u[a];
        m[w] = m[a];
        rho[w] = rho[a];
        p[w] = p[a];
        phase[w] = phase[a];
        id[w] = id[a];
      }
      ++w;
    }
    resize(w);
  }

  void resize(std::size_t n) {
    r.resize(n, Vec<D>::Zero());
    u.resize(n, Vec<D>::Zero());
    m.resize(n, 0.0);
    rho.resize(n, 0.0);
    p.resize(n, 0.0);
    phase.resize(n, 0);
    id.resize(n, 0);
  }

  void push_back(const Vec<D>& x, const Vec<D>& v, double mass, double density, std::int32_t ph,
                 std::int64_t ident) {
    r.push_back(x);
    u.push_back(v);
    m.push_back(mass);
    rho.push_back(density);
    p.push_back(0.0);
    phase.push_back(ph);
    id.push_back(ident);
  }
};

// A read-only view of the particle arrays with the time they belong to. Observers (output,
// rendering, diagnostics) get only this, so they cannot change the solution.
template <int D>
struct ParticleView {
  std::span<const Vec<D>> r;
  std::span<const Vec<D>> u;
  std::span<const double> m;
  std::span<const double> rho;
  std::span<const double> p;
  std::span<const std::int32_t> phase;
  std::span<const std::int64_t> id;
  double time = 0.0;
  long step = 0;
  Box<D> domain;

  std::size_t size() const { return r.size(); }
};

template <int D>
ParticleView<D> make_view(const Particles<D>& ps, double time, long step, const Box<D>& domain) {
  return ParticleView<D>{ps.r, ps.u, ps.m, ps.rho, ps.p, ps.phase, ps.id, time, step, domain};
}

}  // namespace sph

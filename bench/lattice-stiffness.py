#!/usr/bin/env python3
"""Stiffness of a square particle lattice under a uniform pressure P with the symmetric SPH pressure
term (eq. 2.9) and the cubic spline (bench/results/history-surface.md, session 6).

Displacing the particles by d_b = d exp(i k.x_b) changes the force on a by
    dF_a = -(2 P m / rho^2) D(k) d,   D(k) = sum_b HessW(x_b) (1 - cos k.x_b),
for the modes the density does not see (the SPH gradient symbol g(k) = sum_b grad W(x_b) sin k.x_b
vanishes or is orthogonal to d). A negative eigenvalue lambda of D (units dx = 1) is a mode that
grows at sqrt(2 |lambda| P / rho) / dx. Prints, per h/dx, the most negative one over the
Brillouin zone, its k and the growth coefficient kappa = sqrt(2 |lambda|) (rate = kappa
(P/rho)^(1/2) / dx). Usage: bench/lattice-stiffness.py [h/dx ...] (default 1.3)."""
import math
import sys


def kernel_derivatives(h):
    sigma = 10 / (7 * math.pi * h * h)  # 2-D cubic spline, support 2h

    def d1(r):
        q = r / h
        return sigma / h * (-3 * q + 2.25 * q * q if q < 1 else -0.75 * (2 - q) ** 2 if q < 2 else 0)

    def d2(r):
        q = r / h
        return sigma / h / h * (-3 + 4.5 * q if q < 1 else 1.5 * (2 - q) if q < 2 else 0)

    return d1, d2


def softest_mode(h, n=24):
    d1, d2 = kernel_derivatives(h)
    m = int(2 * h) + 1
    pts = [(i, j) for i in range(-m, m + 1) for j in range(-m, m + 1)
           if (i, j) != (0, 0) and math.hypot(i, j) < 2 * h]
    worst = (math.inf, None)
    for ix in range(n + 1):
        for iy in range(ix + 1):
            if ix == iy == 0:
                continue
            kx, ky = math.pi * ix / n, math.pi * iy / n
            dm = [[0.0, 0.0], [0.0, 0.0]]
            g = [0.0, 0.0]
            for i, j in pts:
                r = math.hypot(i, j)
                e = (i / r, j / r)
                a, b = d2(r), d1(r) / r
                f, s = 1 - math.cos(kx * i + ky * j), math.sin(kx * i + ky * j)
                for p in range(2):
                    for q in range(2):
                        dm[p][q] += (b * (p == q) + (a - b) * e[p] * e[q]) * f
                    g[p] += d1(r) * e[p] * s
            gn = math.hypot(*g)
            if gn > 1e-9 * max(1.0, abs(dm[0][0])):  # the mode across g: no density response
                t = (-g[1] / gn, g[0] / gn)
                lam = sum(t[p] * dm[p][q] * t[q] for p in range(2) for q in range(2))
            else:
                a, b, c = dm[0][0], dm[0][1], dm[1][1]
                lam = (a + c) / 2 - math.sqrt(((a - c) / 2) ** 2 + b * b)
            if lam < worst[0]:
                worst = (lam, (ix / n, iy / n))
    return worst


for arg in sys.argv[1:] or ["1.3"]:
    lam, k = softest_mode(float(arg))
    kappa = math.sqrt(2 * -lam) if lam < 0 else 0.0
    print(f"h/dx {arg}: lowest eigenvalue {lam:.4f} at k = ({k[0]:.2f}, {k[1]:.2f}) pi/dx, "
          f"growth coefficient {kappa:.3f}" + ("" if lam < 0 else " (stable)"))

#!/usr/bin/env bash
# The accuracy-against-cost and stability sweeps (issue 7; their tables and discussion are in
# bench/results/history-readme.md), with `sph sweep`:
#   poiseuille  cases/poiseuille.toml, 3 schemes x 10, 20, 40 particles across x dt factors 1, 2
#   cavity      cases/cavity-re100.toml, 3 schemes x 20^2, 40^2, 80^2 particles, dt factor 1, t = 20
#               (about 45 minutes on the 2-core machine, most of it wcsph at 80^2)
#   cavity-marchi  cases/cavity-re100.toml as shipped, 20^2, 40^2, 80^2: error against Marchi et al.
#   stability   cases/poiseuille.toml (20 across) and the Re = 100 cavity at 20^2 to t = 5,
#               3 schemes x dt factors 0.5, 1, 2, 4, 8
#   taylor-green  cases/taylor-green.toml at 50^2 with and without the particle shifting, dt
#               factors 0.5 to 32 (error against cost and the stability edge; issue 14; results in
#               bench/results/taylor-green-regulariser-2026-12-16.md; about 2 minutes)
#   cavity-shifting  cases/cavity-re100.toml as shipped (h = 2 dx, mesh at dx) with and without the
#               particle shifting: 20^2, 40^2, 80^2 to t = 20 (error against Marchi et al. against
#               wall time) and the stability edge at 20^2 to t = 5, dt factors 0.5 to 8 (issue 14)
#   integrator  the time integrators (time.integrator euler, midpoint) against cost: the Re = 100
#               cavity at 40^2, 80^2 at dt factors 1, 2, and the Re = 1000 cavity at 120^2 to t = 30
#               at time.cfl 1.0, 0.5 (cfl 0.25 with euler: bench/results/history-cavity.md); results
#               in bench/results/history-cavity.md (about 40 minutes on the loaded 2-core machine)
# Each sweep writes into OUT/<name>/ (default OUT=output/sweeps); the small files (sweep.csv,
# sweep.md, the charts) are copied to bench/results/sweep-<name>/.
# Environment: SWEEPS (default "poiseuille stability cavity"), OUT, SPH (the program, default
# build/release/app/sph), NICE (default 10), JOBS (runs at a time, default 1: wall times are
# measured one run at a time).
set -euo pipefail

cd "$(dirname "$0")/.."
SWEEPS=${SWEEPS:-"poiseuille stability cavity"}
OUT=${OUT:-output/sweeps}
SPH=${SPH:-build/release/app/sph}
NICE=${NICE:-10}
JOBS=${JOBS:-1}
all=wcsph,projection,projection-density

sweep() {  # name, then the sph sweep arguments
  local name=$1
  shift
  echo "== $name: sph sweep $* --out $OUT/$name"
  nice -n "$NICE" "$SPH" sweep "$@" --jobs "$JOBS" --out "$OUT/$name"
  mkdir -p "bench/results/sweep-$name"
  cp "$OUT/$name"/sweep.csv "$OUT/$name"/sweep.md "bench/results/sweep-$name/"
  cp "$OUT/$name"/*.png "bench/results/sweep-$name/" 2>/dev/null || true
}

for s in $SWEEPS; do
  case $s in
    poiseuille)
      sweep poiseuille cases/poiseuille.toml --schemes $all --resolutions 10,20,40 \
        --dt-factors 1,2
      ;;
    cavity)
      sweep cavity-re100 cases/cavity-re100.toml --schemes $all --resolutions 20,40,80 \
        --dt-factors 1
      ;;
    cavity-marchi)
      # the case's scheme and mesh (dx / 2), 20^2 to 80^2: the error against Marchi et al. and
      # Ghia against wall time (about 5 minutes on the loaded 2-core machine)
      sweep cavity-re100-marchi cases/cavity-re100.toml --resolutions 20,40,80
      ;;
    stability)
      sweep stability-poiseuille cases/poiseuille.toml --schemes $all --dt-factors 0.5,1,2,4,8
      sweep stability-cavity-re100 cases/cavity-re100.toml --schemes $all --resolutions 20 \
        --dt-factors 0.5,1,2,4,8 --set time.end=5
      ;;
    taylor-green)
      for shifting in fickian none; do
        sweep taylor-green-$shifting cases/taylor-green.toml --dt-factors 0.5,1,2,4,8,10,12,16,32 \
          --set output.vtu=false --set scheme.shifting=$shifting
      done
      ;;
    cavity-shifting)
      for shifting in none fickian; do
        sweep cavity-re100-shifting-$shifting cases/cavity-re100.toml --resolutions 20,40,80 \
          --set output.vtu=false --set scheme.shifting=$shifting
        sweep stability-cavity-re100-shifting-$shifting cases/cavity-re100.toml --resolutions 20 \
          --dt-factors 0.5,1,2,4,8 --set time.end=5 --set output.vtu=false \
          --set scheme.shifting=$shifting
      done
      ;;
    integrator)
      sweep integrator-re100 cases/cavity-re100.toml --resolutions 40,80 --dt-factors 1,2 \
        --vary time.integrator=euler,midpoint
      sweep integrator-re1000 cases/cavity-re1000.toml --resolutions 120 \
        --set time.end=30 --set time.steady_tolerance=0 --set output.interval=1 \
        --vary time.cfl=1.0,0.5 --vary time.integrator=midpoint,euler
      ;;
    *)
      echo "unknown sweep '$s' (poiseuille, cavity, cavity-marchi, cavity-shifting, stability," \
        "taylor-green, integrator)" >&2
      exit 2
      ;;
  esac
done

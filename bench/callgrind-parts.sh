#!/usr/bin/env bash
# Instructions per particle-step by part of the step (issue 18): callgrind on one thread, counting
# only inside Solver::step and the diagnostics rows (DiagnosticsObserver::on_step), the exclusive
# cost of each function grouped by name. Exact and independent of the machine's load, unlike
# timings. Usage:
#   bench/callgrind-parts.sh [SPH] [CASE] [STEPS] [--set KEY=VALUE ...]
#   e.g. bench/callgrind-parts.sh build/release/app/sph cases/cavity-re100.toml 20
#        bench/callgrind-parts.sh /work/baseline/sph cases/cavity-re1000.toml 3
# Environment: WORK (a scratch folder, default a new temporary one), KEEP=1 keeps callgrind.out.
# The first steps include one-off costs (CHOLMOD's analysis of a body's geometry at the first
# step, reported in its own row); compare runs of the same steps.
set -euo pipefail
sph=$(realpath "${1:-build/release/app/sph}")
case_file=$(realpath "${2:-cases/cavity-re100.toml}")
steps=${3:-20}
shift $(($# < 3 ? $# : 3))
work=${WORK:-$(mktemp -d)}
mkdir -p "$work"
out="$work/callgrind.out"
OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$out" \
  "--toggle-collect=sph::Solver<*>::step(double)" \
  "--toggle-collect=sph::app::DiagnosticsObserver<*>::on_step(*" \
  "$sph" run "$case_file" --set time.max_steps="$steps" --set output.vtu=false \
  --set analysis.charts=false --set render.final=false "$@" --no-render -q --overwrite \
  --out "$work/run" >"$work/valgrind.log" 2>&1
particles=$(awk -F, '$1 == "particles" {print $2}' "$work/run/summary.csv")
callgrind_annotate --threshold=100 "$out" >"$work/exclusive.txt"
callgrind_annotate --threshold=100 --inclusive=yes "$out" >"$work/inclusive.txt"
python3 - "$work/exclusive.txt" "$work/inclusive.txt" "$particles" "$steps" <<'EOF'
import re, sys
excl, incl, particles, steps = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
# (part, pattern on the function name), first match wins.
parts = [
    ("geometry factorisations (CHOLMOD; once for bodies at rest)", None),
    ("mesh sums (3.5, div U*)", r"MeshSums|MeshBins"),
    ("pair list", r"CellList<\d>::list_pairs|list_row|list_block|list_candidates"),
    ("forces (2.9)", r"ViscousSum|MomentumSum|compute_accelerations"),
    ("density (2.7) [and the fused checks]", r"DensitySum|DensityAndChecksSum|compute_density"),
    ("checks (divergence, disorder, blow-up)", r"divergence_rms|particle_disorder|check_blow_up|disorder"),
    ("Poisson (3.4, 3.12)", r"LdlSolve|PoissonSolver|SeparablePoisson|Eigen::internal::(gebp|gemm|general_matrix)|cholmod|metis|METIS|amd_|camd_|colamd"),
    ("mesh -> particles", r"AuxMesh<\d>::(flux|gradient|interpolate|face_differences)|correct_velocity|correct_positions"),
    ("ghosts, cell list", r"build_ghosts|Neighbourhood|CellList<\d>::build|cell_list"),
    ("other", r""),
]
line = re.compile(r"^\s*([\d,]+) \(\s*[\d.]+%\)\s+(.*)$")
def rows(path):
    for l in open(path):
        m = line.match(l)
        if m and "PROGRAM TOTALS" not in l:
            yield int(m.group(1).replace(",", "")), m.group(2)
total = 0
for l in open(excl):
    if "PROGRAM TOTALS" in l:
        total = int(l.split()[0].replace(",", ""))
one_off = sum(c for c, f in rows(incl) if "PoissonSolver<2>::Impl::ensure_unit_factor" in f
              or "PoissonSolver<3>::Impl::ensure_unit_factor" in f)
sums = {p: 0 for p, _ in parts}
for c, f in rows(excl):
    for p, pat in parts[1:]:
        if re.search(pat, f):
            sums[p] += c
            break
# The one-off factorisation's instructions are in the Poisson row's functions: moved to its own.
sums[parts[0][0]] = one_off
sums["Poisson (3.4, 3.12)"] -= one_off
per = particles * steps
print(f"{particles} particles, {steps} steps, {total:,} Ir in the steps and rows")
print("| part | Ir per particle-step | share |")
print("|---|---|---|")
for p, _ in parts:
    if sums[p]:
        print(f"| {p} | {sums[p] / per:,.0f} | {100 * sums[p] / total:.0f} % |")
steady = total - one_off
print(f"| total without the one-off | {steady / per:,.0f} | |")
EOF
[ "${KEEP:-0}" = 1 ] && echo "kept: $out" || rm -f "$out"

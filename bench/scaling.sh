#!/usr/bin/env bash
# Cost per particle-step of the cavity (cases/cavity-re100.toml, projection-density) at 40^2, 80^2,
# 160^2 and 240^2 particles (issue 7, "Speed"):
#   1. builds the `bench` preset (sph, sph_bench);
#   2. runs the real program for STEPS steps at each size (APP_REPS times, median), no output, no
#      rendering, and reads steps / wall_seconds from summary.csv and the step-loop time from
#      diagnostics.csv (wall at the last step minus wall at step 0, i.e. without the set-up);
#   3. runs sph_bench (REPS repetitions, medians) for the parts of a step;
#   4. prints a table of microseconds per particle-step and writes it to
#      bench/results/scaling-<date>.md, with the load average and the growth of the Poisson part.
# Environment: STEPS (default 20), APP_REPS (3), REPS (5), SIZES ("40 80 160 240"),
#              BENCH_MIN_TIME (benchmarks' own minimum time if unset), NO_BUILD=1 to skip the build.
set -euo pipefail

cd "$(dirname "$0")/.."
root=$(pwd)
STEPS=${STEPS:-20}
APP_REPS=${APP_REPS:-3}
REPS=${REPS:-5}
SIZES=${SIZES:-"40 80 160 240"}
app=build/bench/app/sph
bench=build/bench/bench/sph_bench

if [[ "${NO_BUILD:-0}" != 1 ]]; then
  cmake --preset bench >/dev/null
  cmake --build --preset bench --target sph sph_bench
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
load_before=$(cut -d' ' -f1-3 /proc/loadavg)

# The real program.
echo "N,rep,particles,steps,wall_seconds,loop_seconds,s_neighbourhood,s_density,s_forces,\
s_mesh_sums,s_poisson,s_mesh_to_particles,s_checks" >"$tmp/app.csv"
for n in $SIZES; do
  spacing=$(python3 -c "print(repr(1.0 / $n))")
  for rep in $(seq 1 "$APP_REPS"); do
    out="$tmp/run-$n-$rep"
    "$app" run cases/cavity-re100.toml --set "particles.spacing=$spacing" \
      --set "time.max_steps=$STEPS" --set output.interval=0 --set render.final=false \
      --set analysis.charts=false --set output.vtu=false --no-render -q --out "$out" >/dev/null
    python3 - "$out" "$n" "$rep" >>"$tmp/app.csv" <<'EOF'
import csv, sys
out, n, rep = sys.argv[1:4]
s = dict(csv.reader(open(f"{out}/summary.csv")))
rows = list(csv.DictReader(open(f"{out}/diagnostics.csv")))
loop = float(rows[-1]["wall_seconds"]) - float(rows[0]["wall_seconds"])
parts = ["neighbourhood", "density", "forces", "mesh_sums", "poisson", "mesh_to_particles",
         "checks"]
seconds = ",".join(s.get(f"seconds_{p}", "nan") for p in parts)
print(f"{n},{rep},{s['particles']},{s['steps']},{s['wall_seconds']},{loop},{seconds}")
EOF
    echo "sph run N=$n rep $rep: $(tail -1 "$tmp/app.csv")" >&2
  done
done

# The parts, medians of REPS repetitions.
filter='BM_(CellList|DensitySum|MomentumSum|MeshDensity|MeshDensityCellList|MeshDivergence|MeshGradient|PoissonBackSub|PoissonPcg|Step)/'
sizes_re=$(echo "$SIZES" | tr ' ' '|')
extra=()
[[ -n "${BENCH_MIN_TIME:-}" ]] && extra+=("--benchmark_min_time=$BENCH_MIN_TIME")
"$bench" --benchmark_filter="${filter}N:(${sizes_re})(/|$)" --benchmark_format=csv \
  --benchmark_repetitions="$REPS" --benchmark_report_aggregates_only=true "${extra[@]}" \
  >"$tmp/bench.csv" 2>"$tmp/bench.err" || { cat "$tmp/bench.err" >&2; exit 1; }
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

mkdir -p bench/results
result="bench/results/scaling-$(date +%F).md"
python3 - "$tmp/app.csv" "$tmp/bench.csv" "$STEPS" "$APP_REPS" "$REPS" "$load_before" \
  "$load_after" "$(nproc)" "$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?')" \
  >"$tmp/table.md" <<'EOF'
import csv, io, math, statistics, sys
from collections import defaultdict

app_csv, bench_csv, steps, app_reps, reps, load0, load1, cores, commit = sys.argv[1:10]

app = defaultdict(list)
for r in csv.DictReader(open(app_csv)):
    app[int(r["N"])].append(r)

# Google Benchmark's CSV: a header line starting with "name", then one line per aggregate.
text = open(bench_csv).read()
text = text[text.index("name,"):]
med = {}  # (benchmark, N, extra arg) -> (wall us per call, CPU us per call, particles)
scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
for r in csv.DictReader(io.StringIO(text)):
    name = r["name"].strip('"')
    if not name.endswith("_median"):
        continue
    parts = name[: -len("_median")].split("/")
    args = dict(p.split(":") for p in parts[1:] if ":" in p)
    key = (parts[0], int(args["N"]), int(args.get("layout", args.get("scheme", 0))))
    u = scale[r["time_unit"]]
    med[key] = (float(r["real_time"]) * u, float(r["cpu_time"]) * u, float(r["particles"]))

CPU = False  # per-particle columns from wall time (False) or CPU time (True)

def us_pp(bm, n, extra=0):
    v = med.get((bm, n, extra))
    return (v[1] if CPU else v[0]) / v[2] if v else float("nan")

def us_call(bm, n, extra=0):
    v = med.get((bm, n, extra))
    return v[0] if v else float("nan")

sizes = sorted(app)
def f(x):
    return "n/a" if math.isnan(x) else (f"{x:.3g}" if x < 100 else f"{x:.0f}")
print(f"Cavity (cases/cavity-re100.toml, projection-density), {steps} steps per run; `sph run` "
      f"median of {app_reps} runs, parts median of {reps} repetitions of sph_bench. "
      f"{cores} cores, load average {load0} before, {load1} after (1, 5, 15 min). Commit {commit}.")
print()
def per_particle_table(title):
    print(f"Microseconds per particle-step, from {title} (the Poisson columns: per mesh cell, N^2 "
          "cells):")
    print()
    cols = ["N", "particles", "steps", "wall s", "run loop", "step pd", "parts pd", "step proj",
            "step wcsph",
            "cell list", "density", "forces", "forces lattice", "forces shuffled", "mesh sums",
            "mesh grad",
            "Poisson back-sub", "Poisson PCG"]
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for n in sizes:
        rows = app[n]
        wall = statistics.median(float(r["wall_seconds"]) for r in rows)
        loop = statistics.median(float(r["loop_seconds"]) for r in rows)
        parts_n = int(rows[0]["particles"])
        nsteps = int(rows[0]["steps"])
        loop_pp = loop / (nsteps * parts_n) * 1e6 if nsteps else float("nan")
        mesh = us_pp("BM_MeshDensity", n) + us_pp("BM_MeshDivergence", n)
        # The parts of one projection-density step added up (the diagnostics' divergence pair
        # loop counted as one density sum): how much of the step the benchmarks cover.
        model = (2 * us_pp("BM_CellList", n) + us_pp("BM_DensitySum", n, 1)
                 + us_pp("BM_MomentumSum", n, 1) + us_pp("BM_MeshDensity", n)
                 + us_pp("BM_MeshDivergence", n) + 2 * us_pp("BM_MeshGradient", n)
                 + us_pp("BM_PoissonBackSub", n) + us_pp("BM_PoissonPcg", n))
        vals = [str(n), str(parts_n), str(nsteps), f"{wall:.2f}", f(loop_pp),
                f(us_pp("BM_Step", n, 2)), f(model), f(us_pp("BM_Step", n, 1)),
                f(us_pp("BM_Step", n, 0)),
                f(us_pp("BM_CellList", n)), f(us_pp("BM_DensitySum", n, 1)),
                f(us_pp("BM_MomentumSum", n, 1)), f(us_pp("BM_MomentumSum", n, 0)),
                f(us_pp("BM_MomentumSum", n, 2)), f(mesh), f(us_pp("BM_MeshGradient", n)),
                f(us_pp("BM_PoissonBackSub", n)), f(us_pp("BM_PoissonPcg", n))]
        print("| " + " | ".join(vals) + " |")
    print()

# The real program's own timers (summary.csv seconds_*): microseconds per particle-step by part.
part_names = ["neighbourhood", "density", "forces", "mesh_sums", "poisson", "mesh_to_particles",
              "checks"]
print("Microseconds per particle-step by part, from `sph run`'s own timers (summary.csv "
      "`seconds_*`, medians of the runs; wall-clock, set-up and first factorisation included in "
      "`poisson`):")
print()
print("| N | particles | " + " | ".join(p.replace("_", " ") for p in part_names) + " | sum |")
print("|" + "---|" * (len(part_names) + 3))
for n in sizes:
    rows = app[n]
    parts_n, nsteps = int(rows[0]["particles"]), int(rows[0]["steps"])
    vals = [statistics.median(float(r[f"s_{p}"]) for r in rows) / (nsteps * parts_n) * 1e6
            for p in part_names]
    print(f"| {n} | {parts_n} | " + " | ".join(f(v) for v in vals) + f" | {f(sum(vals))} |")
print()

per_particle_table("wall-clock time")
CPU = True
per_particle_table("CPU time (less sensitive to the load; run loop and wall stay wall-clock)")
CPU = False

print("Milliseconds per call:")
print()
cols = ["N", "step pd", "step proj", "step wcsph", "cell list", "density", "forces",
        "mesh density", "mesh divergence", "mesh grad", "Poisson back-sub", "Poisson PCG"]
print("| " + " | ".join(cols) + " |")
print("|" + "---|" * len(cols))
for n in sizes:
    ms = lambda bm, e=0: f(us_call(bm, n, e) / 1e3)
    print("| " + " | ".join([str(n), ms("BM_Step", 2), ms("BM_Step", 1), ms("BM_Step", 0),
                             ms("BM_CellList"), ms("BM_DensitySum", 1), ms("BM_MomentumSum", 1),
                             ms("BM_MeshDensity"), ms("BM_MeshDivergence"), ms("BM_MeshGradient"),
                             ms("BM_PoissonBackSub"), ms("BM_PoissonPcg")]) + " |")
print()
if len(sizes) >= 2:
    a, b = sizes[0], sizes[-1]
    for bm, label in [("BM_PoissonBackSub", "back-substitution"), ("BM_PoissonPcg", "PCG solve"),
                      ("BM_MomentumSum", "force sum"), ("BM_Step", "projection-density step")]:
        extra = {"BM_Step": 2, "BM_MomentumSum": 1}.get(bm, 0)
        ta, tb = us_call(bm, a, extra), us_call(bm, b, extra)
        if math.isnan(ta) or math.isnan(tb) or ta <= 0:
            continue
        k = math.log(tb / ta) / math.log((b * b) / (a * a))
        print(f"- {label}: {ta / 1e3:.3g} ms at {a}^2 -> {tb / 1e3:.3g} ms at {b}^2, "
              f"time ~ cells^{k:.2f} (per cell x{(tb / b**2) / (ta / a**2):.2f}).")
print()
print("Columns: `wall s` whole `sph run` (set-up, factorisation, steps); `run loop` the step loop "
      "of `sph run` from diagnostics.csv; `step *` one Solver<2>::step() in sph_bench (pd = "
      "projection-density, proj = projection, wcsph c = 10); `parts pd` the parts below added up "
      "as a projection-density step uses them; `mesh sums` the density (eq. 3.5) "
      "plus the divergence at the cell centres; `mesh grad` AuxMesh gradient + interpolation at "
      "every particle; density, forces, mesh and cell list on the jittered lattice (layout 1), "
      "`forces lattice` on the exact lattice, `forces shuffled` jittered in random memory order. "
      "A projection-density step does 2 neighbourhoods (at r~ positions and masses only), "
      "1 cell list and 1 pair list (replayed by the density sum, the forces and the "
      "diagnostics), 1 density sum, 1 force sum, 1 mesh density, 1 mesh divergence (which also "
      "gives rho^n), 2 mesh gradients, 1 back-substitution and 1 PCG solve (about 3 "
      "back-substitutions); the diagnostics' divergence pair loop "
      "runs on diagnostics rows only (every 10 steps in the cavity cases).")
EOF

cat "$tmp/table.md"
{
  echo "# Cavity scaling, $(date '+%F %H:%M')"
  echo
  cat "$tmp/table.md"
} >"$result"
echo >&2
echo "written: $result" >&2

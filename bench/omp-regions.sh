#!/usr/bin/env bash
# Parallel regions per step that wake a second thread (issue 18): runs CASE for STEPS1 and STEPS2
# steps with two OpenMP threads under an LD_PRELOAD wrapper of libgomp's GOMP_parallel, which
# counts the calls with more than one thread (a region whose `if` clause is false is entered with
# one thread and wakes nobody), and prints the difference per step (the set-up cancels) and the
# calling addresses of the regions of the longer run.
# Usage: bench/omp-regions.sh [SPH] [CASE] [STEPS1] [STEPS2]
#   defaults: build/release/app/sph cases/cavity-re100.toml 10 30
set -euo pipefail
cd "$(dirname "$0")/.."
SPH=${1:-build/release/app/sph}
CASE=${2:-cases/cavity-re100.toml}
S1=${3:-10}
S2=${4:-30}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/count.c" <<'C'
#define _GNU_SOURCE
#include <dlfcn.h>
#include <execinfo.h>
#include <stdio.h>
#include <stdlib.h>
enum { kMax = 256 };
static unsigned long threaded, serial, counts[kMax];
static void* callers[kMax];
static int ncallers;
static void report(void) {
  fprintf(stderr, "regions %lu %lu\n", threaded, serial);
  for (int i = 0; i < ncallers; ++i) {
    char** s = backtrace_symbols(&callers[i], 1);
    fprintf(stderr, "  %8lu %s\n", counts[i], s ? s[0] : "?");
  }
}
void GOMP_parallel(void (*fn)(void*), void* data, unsigned num_threads, unsigned flags) {
  static void (*real)(void (*)(void*), void*, unsigned, unsigned);
  if (!real) {
    real = (void (*)(void (*)(void*), void*, unsigned, unsigned))dlsym(RTLD_NEXT, "GOMP_parallel");
    atexit(report);
  }
  if (num_threads == 1) {
    ++serial;
  } else {
    ++threaded;
    void* ra = __builtin_return_address(0);
    int i = 0;
    while (i < ncallers && callers[i] != ra) ++i;
    if (i == ncallers && ncallers < kMax) callers[ncallers++] = ra;
    if (i < kMax) ++counts[i];
  }
  real(fn, data, num_threads, flags);
}
C
cc -O2 -shared -fPIC -o "$tmp/count.so" "$tmp/count.c" -ldl
count() {
  LD_PRELOAD="$tmp/count.so" OMP_NUM_THREADS=2 "$SPH" run "$CASE" --set "time.max_steps=$1" \
    --set output.vtu=false --set analysis.charts=false --set render.final=false --no-render -q \
    --overwrite --out "$tmp/out" >/dev/null 2>"$tmp/regions-$1.txt"
  awk '/^regions/{print $2}' "$tmp/regions-$1.txt"
}
r1=$(count "$S1")
r2=$(count "$S2")
echo "$CASE: $(python3 -c "print(f'{($r2 - $r1) / ($S2 - $S1):.2f}')") parallel regions per step" \
  "(two threads; $r1 in $S1 steps, $r2 in $S2)"
echo "regions of the $S2-step run by caller (addr2line -e $SPH -f -C ADDRESS):"
grep -v '^regions' "$tmp/regions-$S2.txt"

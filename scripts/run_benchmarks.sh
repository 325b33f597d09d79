#!/usr/bin/env bash
# Builds the benchmarks (Release) and runs bench_planar twice: as PCL users get it, then with
# ../shared/tools/gomp_inline_shim.so preloaded (removes the OpenMP region FLANN opens per
# kd-tree query; results are bit-identical, only PCL's time changes). Writes console logs and
# Google Benchmark JSON to <build>/bench_results/ and prints the medians and drl-vs-PCL ratios.
#
#   scripts/run_benchmarks.sh [bench_planar options, e.g. --benchmark_filter=WholeUpdate]
#
# Environment: DRL_BENCH_BUILD (build dir, default build-bench), DRL_JOBS (default 2, at most
# 2), DRL_BENCH_SECONDS (target seconds per repetition, default 0.5).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
build="${DRL_BENCH_BUILD:-build-bench}"
jobs="${DRL_JOBS:-2}"
[ "$jobs" -gt 2 ] && jobs=2  # 2-core machines: more jobs only thrash
shared="$root/../shared"
results="$build/bench_results"

echo "== Release build ($build) =="
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build" --target bench_planar -j "$jobs"
mkdir -p "$results"

shim=""
if [ -f "$shared/tools/gomp_inline_shim.c" ]; then
  shim="$(cd "$build" && pwd)/gomp_inline_shim.so"
  gcc -O2 -shared -fPIC "$shared/tools/gomp_inline_shim.c" -o "$shim"
else
  echo "note: $shared/tools/gomp_inline_shim.c not found: only the run without the shim"
fi

bench="$build/benchmarks/bench_planar"
run() {  # run NAME [env...]
  local name="$1"
  shift
  echo
  echo "== bench_planar ($name), load average: $(cut -d' ' -f1-3 /proc/loadavg) =="
  rm -f "$results/bench_planar_$name.json"
  env "$@" "$bench" --benchmark_format=console \
    --benchmark_out="$results/bench_planar_$name.json" --benchmark_out_format=json \
    "${bench_args[@]}" 2>&1 | tee "$results/bench_planar_$name.txt"
}
bench_args=("$@")
run plain
[ -n "$shim" ] && run shim LD_PRELOAD="$shim"

[ -f "$results/bench_planar_plain.json" ] || { echo "no results (shared data missing?)"; exit 0; }

echo
echo "== Summary (medians of 5 repetitions, microseconds per scan) =="
python3 - "$results/bench_planar_plain.json" "$results/bench_planar_shim.json" <<'EOF'
import json, os, sys

def load(path):
    """base benchmark name -> (real_time median, cpu_time median) in us; context."""
    if not os.path.exists(path):
        return {}, {}
    data = json.load(open(path))
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
    out = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        f = scale[b["time_unit"]]
        out[b["run_name"].split("/")[0]] = (b["real_time"] * f, b["cpu_time"] * f)
    return out, data.get("context", {})

plain, ctx_plain = load(sys.argv[1])
shim, ctx_shim = load(sys.argv[2])
for label, ctx in (("without shim", ctx_plain), ("with shim", ctx_shim)):
    if ctx:
        print("load average at start (%s): %s" % (label, " ".join("%.2f" % x for x in ctx.get("load_avg", []))))

def cell(d, name, i):
    return "%10.1f" % d[name][i] if name in d else "%10s" % "-"

print("%-42s %10s %10s %10s %10s" % ("benchmark", "real", "cpu", "real+shim", "cpu+shim"))
names = list(plain) + [n for n in shim if n not in plain]
for name in names:
    print("%-42s %s %s %s %s" % (name, cell(plain, name, 0), cell(plain, name, 1),
                                 cell(shim, name, 0), cell(shim, name, 1)))

drl = "BM_WholeUpdate_drl"
print()
print("ratios median(PCL) / median(%s):" % drl)
print("%-42s %10s %10s %10s %10s" % ("", "real", "cpu", "real+shim", "cpu+shim"))
for pcl in ("BM_WholeUpdate_PCL", "BM_WholeUpdate_PCL_OwnPreprocessing",
            "BM_WholeUpdate_PCL_TreeRebuiltPerAlign"):
    cells = []
    for d in (plain, shim):
        for i in (0, 1):
            cells.append("%9.1fx" % (d[pcl][i] / d[drl][i]) if pcl in d and drl in d else "%10s" % "-")
    print("%-42s %s" % (pcl, " ".join(cells)))

if drl in plain:
    t = plain[drl][0]
    print()
    print("target: drl whole update <= 500 us median: %.1f us -> %s" % (t, "met" if t <= 500 else "NOT met"))
    if "BM_WholeUpdate_PCL" in plain:
        r = plain["BM_WholeUpdate_PCL"][0] / t
        print("target: >= 50x faster than plain PCL (no shim): %.1fx -> %s" % (r, "met" if r >= 50 else "NOT met"))
EOF

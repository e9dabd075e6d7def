#!/usr/bin/env bash
# Builds cmfm_bench in Release (its own build directory, build-bench) and runs every benchmark case
# with cmfm and with SciPy on the same exported matrices, then prints a Markdown table of the
# results (BENCHMARKS.md explains the cases and the columns).
#
# Usage: bash bench/run_benchmarks.sh [options]
#   --blas system|openblas  BLAS for cmfm's CHOLMOD: the system's libblas.so.3 alternative
#                           (default), or OpenBLAS (package libopenblas0-pthread) chosen for
#                           cmfm_bench alone through LD_LIBRARY_PATH, whatever the alternative
#                           says. SciPy always uses the OpenBLAS bundled with its wheel.
#                           Debian 12's OpenBLAS 0.3.21 does not know recent Xeons (this
#                           machine's family 6 model 207) and falls back to its generic
#                           "Prescott" SSE3 kernels, 4-5x slower than its AVX-512 ones: on a CPU
#                           with avx512f the script sets OPENBLAS_CORETYPE=SkylakeX unless
#                           OPENBLAS_CORETYPE is already set.
#   --cases LIST            comma-separated subset of: lattice-1e4,lattice-1e5,lattice-1e6,
#                           loop-1e4,loop-1e5,loops4-1e4,loops40-1e5 (default: all)
#   --scipy-timeout S       wall-time limit of one SciPy run (default 900 s)
#   --scipy-memory GIB      address-space limit of one SciPy run (default 16 GiB of the 24 GiB
#                           machine, so that SuperLU's fill cannot push the machine into the
#                           OOM killer)
#   --no-breakdown          skip cmfm_bench --breakdown (the extra CHOLMOD timings)
#   --no-scipy              run cmfm only (no export, no SciPy)
#   --quiet-load L          before each case, wait (at most --quiet-wait S seconds, default 600)
#                           until the 1-minute load average is below L (default: no wait). The
#                           load before, between and after the two tools is recorded either way.
#   --out DIR               results directory (default build-bench/results): results.jsonl,
#                           results.md and one log per case; the exports go to DIR/export and
#                           are deleted after each case.
#   --table-only            rebuild DIR/results.md from DIR/results.jsonl and print it (no runs)
set -euo pipefail
cd "$(dirname "$0")/.."
# The project's virtual environment (scripts/setup.sh) has numpy and SciPy.
venv_python="$PWD/.venv/bin/python"
python3() { "$venv_python" "$@"; }

blas=system
cases="lattice-1e4,loop-1e4,loops4-1e4,loop-1e5,loops40-1e5,lattice-1e5,lattice-1e6"
scipy_timeout=900
scipy_memory_gib=16
breakdown=--breakdown
out=build-bench/results
scipy=1
quiet_load=""
quiet_wait=600
table_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --blas) blas="$2"; shift 2 ;;
    --cases) cases="$2"; shift 2 ;;
    --scipy-timeout) scipy_timeout="$2"; shift 2 ;;
    --scipy-memory) scipy_memory_gib="$2"; shift 2 ;;
    --no-breakdown) breakdown=""; shift ;;
    --no-scipy) scipy=0; shift ;;
    --quiet-load) quiet_load="$2"; shift 2 ;;
    --quiet-wait) quiet_wait="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --table-only) table_only=1; shift ;;
    -h|--help) sed -n "2,30p" "$0"; exit 0 ;;
    *) echo "run_benchmarks.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done

make_table() {
  python3 - "$out/results.jsonl" "$(head -4 "$out/machine.txt" | tail -1)" > "$out/results.md" <<'EOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
blas = sys.argv[2]
def t(x):
    return "-" if x is None else (f"{x:.3f}" if x < 10 else f"{x:.1f}")
print(f"{blas}\n")
print("| case | DOFs | nnz(K) | cmfm build [s] | cmfm assembly [s] wall (CPU) | cmfm 20 modes [s] wall (CPU) | cmfm peak RSS [MiB] "
      "| SciPy read [s] | SciPy eigsh [s] | SciPy peak RSS [MiB] | max rel. freq. diff | eigsh / cmfm modes "
      "| error vs RQ: cmfm / SciPy | load (1 min) |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
for r in rows:
    c, s = r["cmfm"], r.get("scipy")
    if s and "solve_s" in s:
        read, solve, rss = t(s["read_s"]), t(s["solve_s"]), f"{s['peak_rss_mb']:.0f}"
        diff = s.get("max_rel_diff")
        diff = "-" if diff is None else f"{diff:.1e}" + ("" if s.get("agree") else " **(> 1e-6)**")
        ratio = f"{s['solve_s'] / c['modes_s']:.2f}x"
        ref = f"{s['ref_rel_err_cmfm']:.1e} / {s['ref_rel_err_scipy']:.1e}" if "ref_rel_err_cmfm" in s else "-"
    else:
        ref = "-"
        note = r.get("scipy_note", "no result")
        read, solve, rss, diff, ratio = "-", note, "-", "-", f"> {float(note.split()[4]) / c['modes_s']:.1f}x" if note.startswith("did not finish") else "-"
        if "scipy_progress" in r:
            read = r["scipy_progress"].split(" in ")[1].split(" s,")[0]
    load = "/".join(f"{x:.1f}" for x in r["load"])
    print(f"| {r['case']} | {c['dofs']} | {c['nnz']} | {t(c['build_s'])} | {t(c['assembly_s'])} ({t(c.get('assembly_cpu_s'))}) "
          f"| {t(c['modes_s'])} ({t(c.get('modes_cpu_s'))}) "
          f"| {c['peak_rss_mb']:.0f} | {read} | {solve} | {rss} | {diff} | {ratio} | {ref} | {load} |")
print()
print("Breakdown (cmfm_bench --breakdown: the pieces of assemble() and undamped_modes(), timed separately):\n")
print("| case | assembly w/o static solve [s] | CHOLMOD ordering | nnz(L) | flops | analyse [s] | factorise [s] | GFlop/s "
      "| one solve [s] | solves | solves total [s] | rest: Lanczos, M products, copies [s] | one M x [s] |")
print("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for r in rows:
    c = r["cmfm"]
    if "cholmod_factorize_s" not in c:
        continue
    rest = c["modes_s"] - c["cholmod_analyze_s"] - c["cholmod_factorize_s"] - c["solves_total_s"]
    print(f"| {r['case']} | {t(c['assembly_conventional_s'])} | {c['cholmod_ordering']}{' supernodal' if c['cholmod_supernodal'] else ' simplicial'} "
          f"| {c['cholmod_lnz']:.3g} | {c['cholmod_flops']:.3g} | {t(c['cholmod_analyze_s'])} | {t(c['cholmod_factorize_s'])} "
          f"| {c['cholmod_flops'] / c['cholmod_factorize_s'] / 1e9:.2f} | {c['cholmod_solve_s']:.4f} | {c['lanczos_operations']} "
          f"| {t(c['solves_total_s'])} | {t(rest)} | {c['mass_product_s']:.4f} |")
EOF
  cat "$out/results.md"
}

if [ "$table_only" = 1 ]; then
  make_table
  exit 0
fi

cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMFM_BUILD_BENCH=ON -DCMFM_BUILD_TESTS=OFF >/dev/null
cmake --build build-bench --target cmfm_bench >/dev/null
bench=build-bench/bench/cmfm_bench

blas_env=()
coretype=""
case "$blas" in
  system) ;;
  openblas)
    dir=/usr/lib/x86_64-linux-gnu/openblas-pthread
    if [ ! -e "$dir/libblas.so.3" ]; then
      echo "run_benchmarks.sh: $dir/libblas.so.3 is missing: apt-get install libopenblas0-pthread" >&2
      exit 2
    fi
    coretype="${OPENBLAS_CORETYPE:-}"
    if [ -z "$coretype" ] && grep -qw avx512f /proc/cpuinfo; then coretype=SkylakeX; fi
    blas_env=(env "LD_LIBRARY_PATH=$dir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}")
    if [ -n "$coretype" ]; then blas_env+=("OPENBLAS_CORETYPE=$coretype"); fi ;;
  *) echo "run_benchmarks.sh: --blas must be system or openblas" >&2; exit 2 ;;
esac

mkdir -p "$out"
results="$out/results.jsonl"
: > "$results"

# The machine, as BENCHMARKS.md reports it.
blas_lib=$("${blas_env[@]}" ldd "$bench" | awk '/libblas.so.3/ {print $3}')
{
  echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'), $(awk '/MemTotal/ {printf "%.1f GiB", $2 / 1048576}' /proc/meminfo)"
  echo "os: $(. /etc/os-release && echo "$PRETTY_NAME"), kernel $(uname -r)"
  echo "compiler: $(c++ --version | head -1)"
  echo "cmfm BLAS: $blas_lib -> $(readlink -f "$blas_lib")${coretype:+ (OPENBLAS_CORETYPE=$coretype)}"
  echo "python: $(python3 -c 'import sys, numpy, scipy; print(sys.version.split()[0], "numpy", numpy.__version__, "scipy", scipy.__version__)')"
  echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "$out/machine.txt"

case_args() {
  case "$1" in
    lattice-1e4) echo "--family lattice --dofs 1e4" ;;
    lattice-1e5) echo "--family lattice --dofs 1e5" ;;
    lattice-1e6) echo "--family lattice --dofs 1e6" ;;
    loop-1e4) echo "--family loop --dofs 1e4" ;;
    loop-1e5) echo "--family loop --dofs 1e5" ;;
    loops4-1e4) echo "--family loop --dofs 1e4 --loops 4" ;;
    loops40-1e5) echo "--family loop --dofs 1e5 --loops 40" ;;
    *) echo "run_benchmarks.sh: unknown case '$1'" >&2; return 2 ;;
  esac
}

IFS=, read -r -a case_list <<< "$cases"
for name in "${case_list[@]}"; do
  args=$(case_args "$name")
  export_dir="$out/export/$name"
  rm -rf "$export_dir"
  if [ -n "$quiet_load" ]; then
    waited=0
    while awk -v l="$quiet_load" '{exit !($1 >= l)}' /proc/loadavg && [ "$waited" -lt "$quiet_wait" ]; do
      sleep 10; waited=$((waited + 10))
    done
    echo "== $name: waited ${waited} s for a load below $quiet_load" >&2
  fi
  load_before=$(cut -d' ' -f1 /proc/loadavg)
  echo "== $name: cmfm_bench $args (load $load_before)" >&2
  # shellcheck disable=SC2086
  export_args=()
  if [ "$scipy" = 1 ]; then export_args=(--export "$export_dir"); fi
  if ! "${blas_env[@]}" "$bench" $args --modes 20 "${export_args[@]}" $breakdown \
      > "$out/$name.cmfm.json" 2> "$out/$name.cmfm.log"; then
    echo "cmfm_bench failed on $name:" >&2
    cat "$out/$name.cmfm.log" >&2
    exit 1
  fi
  load_mid=$(cut -d' ' -f1 /proc/loadavg)
  status=0
  : > "$out/$name.scipy.json"
  : > "$out/$name.scipy.log"
  if [ "$scipy" = 1 ]; then
    echo "== $name: compare_scipy.py (limit ${scipy_timeout} s, ${scipy_memory_gib} GiB; load $load_mid)" >&2
    set +e
    (ulimit -v $((scipy_memory_gib * 1024 * 1024)); exec timeout "$scipy_timeout" \
      python3 bench/compare_scipy.py "$export_dir" --cmfm "$out/$name.cmfm.json") \
      > "$out/$name.scipy.json" 2> "$out/$name.scipy.log"
    status=$?
    set -e
  else
    status=-1
  fi
  load_after=$(cut -d' ' -f1 /proc/loadavg)
  rm -rf "$export_dir"
  python3 - "$name" "$status" "$scipy_timeout" "$scipy_memory_gib" "$load_before" "$load_mid" "$load_after" \
    "$out/$name.cmfm.json" "$out/$name.scipy.json" "$out/$name.scipy.log" >> "$results" <<'EOF'
import json, sys
name, status, limit, memory, l0, l1, l2, cmfm_path, scipy_path, log_path = sys.argv[1:]
status = int(status)
cmfm = json.loads(open(cmfm_path).read().strip().splitlines()[-1])
row = {"case": name, "cmfm": cmfm, "scipy_status": status, "load": [float(l0), float(l1), float(l2)]}
lines = [l for l in open(scipy_path).read().splitlines() if l.startswith("{")]
if lines:
    row["scipy"] = json.loads(lines[-1])
log = open(log_path).read()
if status == 124:
    row["scipy_note"] = f"did not finish in {limit} s"
elif "MemoryError" in log or "out of memory" in log.lower() or "not enough memory" in log.lower():
    row["scipy_note"] = f"out of memory ({memory} GiB limit)"
elif status == -1:
    row["scipy_note"] = "not run"
elif status not in (0, 3):
    row["scipy_note"] = f"failed (exit status {status})"
for line in log.splitlines():
    if line.startswith("compare_scipy: read"):
        row["scipy_progress"] = line
print(json.dumps(row))
EOF
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/machine.txt"

make_table

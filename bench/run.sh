#!/usr/bin/env bash
# Runs keyrig's benchmarks and their peers on the same inputs and prints one side-by-side table:
#  * per-frame solve: `keyrig bench` vs Kalidokit's Pose.solve (node) on the same MediaPipe
#    landmarks file (the demo clip tiled to 1815 frames, or LANDMARKS=file);
#  * Google Benchmark (build/ci/bench/keyrig_bench): solve on ~20/50/100-joint rigs, skinning
#    ns/vertex vs the STREAM triad bandwidth of this machine, keypoint JSON parse MB/s;
#  * whole CLI: 216,000 frames (.npy, 1 h at 60 fps) → GLB, and `keyrig batch` on 2 clips.
# Usage: bench/run.sh [BUILD_DIR]   (default build/ci; build it first with the ci preset)
# Needs: node_modules (npm ci), ../shared/data (the video2bvh clip and CesiumMan).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build/ci}
KEYRIG=$BUILD/tools/cli/keyrig
GBENCH=$BUILD/bench/keyrig_bench
DATA=${KEYRIG_DATA_DIR:-../shared/data}
OUT=${BENCH_OUT:-$BUILD/bench-run}
mkdir -p "$OUT"
for f in "$KEYRIG" "$GBENCH"; do [ -x "$f" ] || { echo "run.sh: $f not built (cmake --build --preset ci)" >&2; exit 1; }; done
[ -d node_modules/kalidokit ] || { echo "run.sh: node_modules/kalidokit missing (npm ci)" >&2; exit 1; }

echo "run.sh: machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)" >&2

# 1. The shared MediaPipe landmarks: keyrig's demo clip (121 frames), tiled ×15.
if [ -z "${LANDMARKS:-}" ]; then
  "$KEYRIG" demo -o "$OUT/demo" >/dev/null
  python3 - "$OUT/demo/demo_landmarks.json" "$OUT/landmarks.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["frames"] = d["frames"] * 15
json.dump(d, open(sys.argv[2], "w"))
PY
  LANDMARKS=$OUT/landmarks.json
fi
echo "run.sh: keyrig bench on $LANDMARKS" >&2
"$KEYRIG" bench "$LANDMARKS" --min-time 3 | tee "$OUT/keyrig_bench.txt" >&2
echo "run.sh: Kalidokit on $LANDMARKS" >&2
node bench/kalidokit_bench.mjs "$LANDMARKS" --min-frames 1000 --min-time 3 | tee "$OUT/kalidokit.txt" >&2

# 2. Google Benchmark programs.
echo "run.sh: Google Benchmark" >&2
"$GBENCH" --benchmark_filter='BM_SolveFrame|BM_SkinMesh|BM_StreamTriad|BM_Parse' --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true --benchmark_out="$OUT/gbench.json" --benchmark_out_format=json >&2

# 3. Whole CLI on 216,000 frames, and batch on two clips at once.
NPY=$DATA/keypoints/video2bvh_cxk/3d_pose.npy
MODEL=$DATA/models/gltf/CesiumMan.glb
[ -f "$OUT/cxk_216k.npy" ] || python3 bench/tile_npy.py "$NPY" 240 "$OUT/cxk_216k.npy"
POSE_ARGS=(--layout h36m17 --units mm --up +z)
"$KEYRIG" pose "$MODEL" "$OUT/cxk_216k.npy" "${POSE_ARGS[@]}" -o "$OUT/warm.glb" >/dev/null  # warm file cache
/usr/bin/time -f "%U %S %e %M" -o "$OUT/cli_time.txt" "$KEYRIG" pose "$MODEL" "$OUT/cxk_216k.npy" "${POSE_ARGS[@]}" -o "$OUT/cxk_216k.glb" >/dev/null
mkdir -p "$OUT/clips"
[ -f "$OUT/clips/a.npy" ] || { python3 bench/tile_npy.py "$NPY" 120 "$OUT/clips/a.npy"; cp "$OUT/clips/a.npy" "$OUT/clips/b.npy"; }
/usr/bin/time -f "%e" -o "$OUT/seq_time.txt" bash -c "'$KEYRIG' pose '$MODEL' '$OUT/clips/a.npy' ${POSE_ARGS[*]} -o '$OUT/seq_a.glb' >/dev/null && '$KEYRIG' pose '$MODEL' '$OUT/clips/b.npy' ${POSE_ARGS[*]} -o '$OUT/seq_b.glb' >/dev/null"
/usr/bin/time -f "%e" -o "$OUT/batch_time.txt" "$KEYRIG" batch "$MODEL" "$OUT/clips/a.npy" "$OUT/clips/b.npy" "${POSE_ARGS[@]}" -o "$OUT/batch" >/dev/null

# 4. The table.
python3 - "$OUT" <<'PY'
import json, re, sys
out = sys.argv[1]
def grab(path, pat):
    m = re.search(pat, open(path).read())
    return float(m.group(1)), float(m.group(2))
k_us, k_fps = grab(f"{out}/keyrig_bench.txt", r"solve ([0-9.]+) µs/frame, ([0-9.]+) frames/s")
p_us, p_fps = grab(f"{out}/kalidokit.txt", r"Pose.solve ([0-9.]+) µs/frame, ([0-9.]+) frames/s")
k_cpu = float(re.search(r"CPU time ([0-9.]+) µs/frame", open(f"{out}/keyrig_bench.txt").read()).group(1))
p_cpu = float(re.search(r"CPU time ([0-9.]+) µs/frame", open(f"{out}/kalidokit.txt").read()).group(1))
g = {b["run_name"]: b for b in json.load(open(f"{out}/gbench.json"))["benchmarks"] if b.get("aggregate_name") == "median"}
def gb(prefix):
    return [v for k, v in g.items() if k.startswith(prefix)]
rows = []
rows.append(("solve/frame, MediaPipe-33 → demo humanoid (keyrig bench), wall", f"{k_us:.2f} µs, {k_fps:,.0f} fps",
             f"Kalidokit Pose.solve: {p_us:.2f} µs, {p_fps:,.0f} fps", f"{k_fps / p_fps:.1f}× Kalidokit", "≥ 20×",
             "yes" if k_fps >= 20 * p_fps else "NO"))
rows.append(("same, CPU time", f"{k_cpu:.2f} µs", f"Kalidokit: {p_cpu:.2f} µs", f"{p_cpu / k_cpu:.1f}× Kalidokit", "≥ 20×",
             "yes" if p_cpu >= 20 * k_cpu else "NO"))
for b in gb("BM_SolveFrame/"):
    rows.append((f"solve/frame, {b['label']}", f"{b['us_per_frame']:.2f} µs, {b['items_per_second']:,.0f} fps", "", "", "", ""))
triad = gb("BM_StreamTriad")[0]["bytes_per_second"] / 1e9
for b in gb("BM_SkinMesh/"):
    if b.get("error_occurred"):
        continue  # a kernel this CPU cannot run
    bw = b["bytes_per_second"] / 1e9
    big = b["vertices"] > 100000
    rows.append((f"skin pos+normals, 4 infl., {int(b['vertices']):,} vertices, {b['label']}", f"{b['ns_per_vertex']:.2f} ns/vertex, {bw:.2f} GB/s",
                 f"STREAM triad {triad:.2f} GB/s" if big else "(in cache)", f"{100 * bw / triad:.0f}% of triad" if big else "",
                 "≥ 50%" if big else "", ("yes" if bw >= 0.5 * triad else "NO") if big else ""))
for b in gb("BM_Parse"):
    mbs = b["bytes_per_second"] / 1e6
    rows.append((b["run_name"].replace("BM_ParseKeypoints_", "parse ") + f" ({b['input_MB']:.1f} MB)", f"{mbs:.0f} MB/s", "", "", "≥ 300 MB/s",
                 "yes" if mbs >= 300 else "NO"))
user, system, sec, kb = open(f"{out}/cli_time.txt").read().split()[-4:]
sec, cpu = float(sec), float(user) + float(system)
rows.append(("keyrig pose, 216,000 frames .npy → GLB (CesiumMan), wall", f"{sec:.2f} s, {216000 / sec:,.0f} fps, {int(kb) // 1024} MB RSS", "", "", "≤ 3 s",
             "yes" if sec <= 3 else "NO"))
rows.append(("same, CPU time (user + sys)", f"{cpu:.2f} s", "", "", "≤ 3 s", "yes" if cpu <= 3 else "NO"))
seq = float(open(f"{out}/seq_time.txt").read().split()[-1])
bat = float(open(f"{out}/batch_time.txt").read().split()[-1])
rows.append(("keyrig batch, 2 × 108,000 frames, wall", f"{bat:.2f} s", f"one by one: {seq:.2f} s", f"{seq / bat:.2f}× faster", "uses all cores", ""))
w = [max(len(r[i]) for r in rows + [("what", "keyrig", "peer / floor", "ratio", "target", "met")]) for i in range(6)]
def line(r): return "| " + " | ".join(c.ljust(w[i]) for i, c in enumerate(r)) + " |"
import os
print(f"machine: {os.cpu_count()} cores, load average {open('/proc/loadavg').read().split()[0]} at the end of the run")
print(line(("what", "keyrig", "peer / floor", "ratio", "target", "met")))
print("|" + "|".join("-" * (x + 2) for x in w) + "|")
for r in rows: print(line(r))
PY

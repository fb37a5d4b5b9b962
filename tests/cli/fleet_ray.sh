#!/usr/bin/env bash
# Fleet batch mode (tools/fleet/ffvo_fleet.py) against a REAL Ray cluster started here on
# loopback: a head (no CPUs: it only schedules) and two worker nodes with 2 CPUs each. Seven
# small synthetic drives, one of them corrupt: it fails once with ffvo's own message and is not
# retried; the others finish. One drive's ffvo is SIGKILLed mid-run: Ray retries the task, the
# retry resumes the committed chunks (resumed, not recomputed) and ends with the same poses as
# an uninterrupted run, no chunk twice, no frame lost. Then a rerun from an equivalent CSV
# manifest skips every finished drive. The cluster is always torn down (trap), by the process
# groups this script started.
#
# Ray comes from PyPI (tools/requirements-fleet.txt) into <build>/fleet-venv, created if missing
# (FFVO_FLEET_VENV overrides the folder).
set -euo pipefail
ffvo=$(readlink -f "$1")
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$(dirname "$ffvo")/.." && pwd)
venv=${FFVO_FLEET_VENV:-$build/fleet-venv}
fail() { echo "FAIL: $*" >&2; exit 1; }
t_start=$(date +%s)

source "$src/tools/fleet/local_cluster.sh"
fleet_venv "$venv" || fail "no Ray venv in $venv"
py=$FLEET_PY
fleet="$src/tools/fleet/ffvo_fleet.py"

# A short folder: Ray's Unix socket paths live under its temp dir (107-byte limit).
tmp=$(mktemp -d /tmp/ffvo-fleet.XXXXXX)
cluster_init "$tmp"
trap 'cluster_teardown; rm -rf "$tmp"' EXIT

# Drives are rendered while the cluster comes up.
synth() { "$ffvo" synth --out "$tmp/drives/$1" --seed "$2" --split test --frames "$3" --width "$4" --height "$5" \
  --supersample 1 > /dev/null; }
mkdir -p "$tmp/drives"
(
  synth d0 1 24 112 42 & synth d1 2 24 112 42 & synth d2 3 24 112 42 & wait
  synth d3 4 48 112 42 & synth bad 5 24 112 42 & synth long 6 96 224 70 & wait
  synth d6 7 24 112 42
  printf 'not a png' > "$tmp/drives/bad/image_2/000005.png"
  "$ffvo" convert "$src/tests/data/golden/tiny_ffvo.safetensors" --out "$tmp/tiny.ffvo" --precision int8 > /dev/null
) > "$tmp/synth.log" 2>&1 &
synth_pid=$!

t0=$(date +%s)
cluster_start_head 0 || fail "no Ray head"
cluster_start_workers 2 2 1500000000 || fail "the Ray workers did not start"
t_cluster=$(( $(date +%s) - t0 ))
wait $synth_pid || fail "synth failed: $(cat "$tmp/synth.log")"

common='"chunk": 8, "overlap": 4, "width": 112, "conf": 0, "no-edge-filter": true, "no-loops": true'
cat > "$tmp/drives.jsonl" <<JSONL
# seven drives: gt on five, one without gt at stride 2, one corrupt, one long (killed mid-run)
{"id": "d0", "path": "drives/d0", "camera": "kitti", "gt": "drives/d0/poses.txt", "options": {$common}}
{"id": "d1", "path": "drives/d1", "gt": "drives/d1/poses.txt", "options": {$common, "no-map": true}}
{"id": "d2", "path": "drives/d2", "gt": "drives/d2/poses.txt", "options": {$common, "no-map": true}}
{"id": "d3", "path": "drives/d3/image_2", "camera": "images", "stride": 2, "options": {$common, "no-map": true}}
{"id": "bad", "path": "drives/bad", "gt": "drives/bad/poses.txt", "options": {$common, "no-map": true}}
{"id": "long", "path": "drives/long", "gt": "drives/long/poses.txt", "options": {"chunk": 12, "overlap": 6, "width": 224, "no-loops": true, "no-map": true}}
{"id": "d6", "path": "drives/d6", "gt": "drives/d6/poses.txt", "options": {$common, "no-map": true}}
JSONL
root="$tmp/root"
fleet_args=(--out "$root" --model "$tmp/tiny.ffvo" --address "$CLUSTER_ADDRESS" --ffvo "$ffvo" --threads 1
            --max-retries 2)

t0=$(date +%s)
set +e
"$py" "$fleet" run "$tmp/drives.jsonl" "${fleet_args[@]}" > "$tmp/fleet1.out" 2> "$tmp/fleet1.err" &
fleet_pid=$!
set -e
# Kill the long drive's ffvo once two chunks are committed (the pid the task recorded).
killed=0
for _ in $(seq 1 1200); do
  n=$(grep -o '"kind": "chunk"' "$root/long/chunks/manifest.json" 2>/dev/null | wc -l || true)
  if [ "${n:-0}" -ge 2 ] && [ -f "$root/long/fleet/ffvo.pid" ]; then
    pid=$(sed -n 's/.*"pid": \([0-9]*\).*/\1/p' "$root/long/fleet/ffvo.pid")
    # Only that process: its command line names this drive's output folder.
    if tr '\0' ' ' < "/proc/$pid/cmdline" 2>/dev/null | grep -qF -- "--out $root/long "; then
      kill -KILL "$pid" && killed=$n
    fi
    break
  fi
  kill -0 $fleet_pid 2>/dev/null || break
  sleep 0.05
done
set +e; wait $fleet_pid; rc=$?; set -e
t_fleet=$(( $(date +%s) - t0 ))
cat "$tmp/fleet1.out"
[ "$killed" -ge 2 ] || fail "the long drive's ffvo was not killed mid-run (committed=$killed): $(cat "$tmp/fleet1.err")"
[ $rc = 1 ] || fail "fleet exit $rc, expected 1 (one corrupt drive): $(tail -20 "$tmp/fleet1.err")"

# The summary, checked field by field. The declared memory is the estimate for a normal build;
# an AddressSanitizer build adds shadow memory and a quarantine on top (about 1.2-2x here), so
# there the RSS bound is 3x the estimate: still a bound, not a pass for any size.
rss_slack=1
case "$(ldd "$ffvo" 2>/dev/null || true)" in *libasan*) rss_slack=3 ;; esac  # not a pipe into grep -q: pipefail + SIGPIPE
"$py" - "$root" "$killed" "$rss_slack" <<'PY' || fail "summary check failed (see above)"
import json, os, sys
root, killed, rss_slack = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
s = json.load(open(os.path.join(root, "summary.json")))
by = {r["id"]: r for r in s["per_drive"]}
errs = []
def check(ok, msg):
    if not ok: errs.append(msg)
eng = s["engine"]
check(eng["nodes"] == 3 and eng["cluster_cpus"] == 4, f"cluster: {eng}")
check(s["drives"] == 7 and s["done"] == 6 and s["failed"] == 1, f"counts {s['drives']}/{s['done']}/{s['failed']}")
bad = by["bad"]
check(bad["status"] == "failed" and "000005.png" in bad.get("error", ""), f"bad drive: {bad}")
check(bad["attempts"] == 1, f"the corrupt drive was retried: {bad['attempts']} attempts")
frames = {"d0": 24, "d1": 24, "d2": 24, "d3": 24, "long": 96, "d6": 24}
for d, n in frames.items():
    r = by[d]
    check(r["status"] == "done", f"{d}: {r['status']} {r.get('error')}")
    check(r.get("frames") == n and r.get("poses") == n, f"{d}: frames {r.get('frames')} poses {r.get('poses')} != {n}")
    check(os.path.isfile(os.path.join(root, d, "DONE.json")), f"{d}: no DONE.json")
    check(r["declared"]["memory"] > 0 and r["declared"]["num_cpus"] == 1, f"{d}: declared {r['declared']}")
    check(r["peak_rss_mib"] * 2**20 < rss_slack * r["declared"]["memory"], f"{d}: RSS {r['peak_rss_mib']} MiB above {rss_slack} x the declared {r['declared']['memory']}")
    has_gt = d != "d3"
    check((r.get("ate_m") is not None) == has_gt and (r.get("rpe_trans_m") is not None) == has_gt, f"{d}: ATE/RPE {r.get('ate_m')} {r.get('rpe_trans_m')}")
for d in ("d0", "d1", "d2", "d3", "d6"):
    check(by[d]["attempts"] == 1 and by[d]["resumed_chunks"] == 0, f"{d}: attempts {by[d]['attempts']} resumed {by[d]['resumed_chunks']}")
lg = by["long"]
check(lg["attempts"] == 2, f"long: {lg['attempts']} attempts, expected 2 (killed once)")
check(lg["resumed_chunks"] >= killed, f"long: resumed {lg['resumed_chunks']} chunks, {killed} were committed before the kill")
chunks = json.load(open(os.path.join(root, "long", "chunks", "manifest.json")))["chunks"]
ids = [c["id"] for c in chunks if c["kind"] == "chunk"]
check(sorted(ids) == list(range(15)), f"long: chunk ids {ids}, expected 0..14 once each")
att = [json.loads(l) for l in open(os.path.join(root, "long", "fleet", "attempts.jsonl"))]
starts = [a for a in att if a["event"] == "start"]
check([a["resume"] for a in starts] == [False, True], f"long: resume flags {[a['resume'] for a in starts]}")
check([a["exit"] for a in att if a["event"] == "end"] == [-9, 0], f"long: exits {[a.get('exit') for a in att]}")
nodes = {by[d]["node"] for d in frames}
check(len(nodes) == 2, f"drives ran on {nodes}, expected both worker nodes")
txt = open(os.path.join(root, "summary.txt")).read()
check(all(f"\n{d} " in txt for d in frames) and "failed bad:" in txt, "summary.txt lacks rows")
for e in errs: print("  " + e)
sys.exit(1 if errs else 0)
PY
if find "$root" -name '*.tmp.*' | grep -q .; then fail "partial files left: $(find "$root" -name '*.tmp.*')"; fi

# Bitwise the poses of an uninterrupted run.
"$ffvo" run "$tmp/drives/long" --model "$tmp/tiny.ffvo" --out "$tmp/long_ref" --chunk 12 --overlap 6 --width 224 \
  --no-loops --no-map --threads 1 --quiet
cmp -s "$root/long/poses_kitti.txt" "$tmp/long_ref/poses_kitti.txt" || fail "resumed poses differ from an uninterrupted run"

# Rerun from the same drives as CSV: finished drives are skipped (no new attempt), the corrupt
# one fails again at once.
{
  echo "id,path,camera,stride,gt,options"
  c="chunk=8;overlap=4;width=112;conf=0;no-edge-filter;no-loops"
  echo "d0,drives/d0,kitti,1,drives/d0/poses.txt,$c"
  for d in d1 d2 bad d6; do echo "$d,drives/$d,,1,drives/$d/poses.txt,$c;no-map"; done
  echo "d3,drives/d3/image_2,images,2,,$c;no-map"
  echo "long,drives/long,,,drives/long/poses.txt,chunk=12;overlap=6;width=224;no-loops;no-map"
} > "$tmp/drives.csv"
t0=$(date +%s)
before=$(cat "$root"/*/fleet/attempts.jsonl | wc -l)
set +e; "$py" "$fleet" run "$tmp/drives.csv" "${fleet_args[@]}" > "$tmp/fleet2.out" 2> "$tmp/fleet2.err"; rc=$?; set -e
[ $rc = 1 ] || fail "rerun exit $rc: $(tail -5 "$tmp/fleet2.err")"
grep -q "6 finished before, 1 to run" "$tmp/fleet2.err" || fail "rerun did not skip the finished drives: $(cat "$tmp/fleet2.err")"
after=$(cat "$root"/*/fleet/attempts.jsonl | wc -l)
[ $(( after - before )) = 2 ] || fail "rerun made $(( (after - before) / 2 )) attempts, expected 1 (the corrupt drive)"
grep -q "6 skipped" "$tmp/fleet2.out" || fail "rerun summary: $(cat "$tmp/fleet2.out")"
t_rerun=$(( $(date +%s) - t0 ))

# A bad manifest is refused before anything runs, naming file and line.
printf '{"path": "drives/d0", "options": {"model": "x"}}\n' > "$tmp/badman.jsonl"
set +e; out=$("$py" "$fleet" run "$tmp/badman.jsonl" "${fleet_args[@]}" 2>&1); rc=$?; set -e
[ $rc = 2 ] && echo "$out" | grep -q "badman.jsonl:1: unknown or fleet-owned option 'model'" || fail "bad manifest: rc=$rc $out"

echo "fleet_ray: cluster up in ${t_cluster} s, first fleet run ${t_fleet} s, rerun ${t_rerun} s, whole test $(( $(date +%s) - t_start )) s"
echo "fleet_ray: all checks passed"

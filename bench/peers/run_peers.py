#!/usr/bin/env python3
"""The FFVO network in our runtime and in the runtimes users would pick instead, side by side in
one run on this machine: same weights, same input, same thread counts (issue 8 section 2).

  build-peers/venv/bin/python bench/peers/run_peers.py --arch small --ffvo build-peers/tools/ffvo
  build-peers/venv/bin/python bench/peers/run_peers.py --arch full --frames 1 --threads 2 \
      --rounds 1 --iters 1 --ckpt out/pi3_random.safetensors --pose-ckpt out/pose_random.safetensors

Steps (each skipped when its output exists in --work): export_models.py (checkpoint, frames,
PyTorch f32 reference outputs, ONNX), `ffvo convert` to f32 and int8 blobs, quantize_models.py
(ORT dynamic int8, OpenVINO IR f32 + NNCF int8). Then ROUNDS rounds; in each round every
(threads, runtime) pair runs once in its own worker process (worker.py), so slow drifts of the
machine load hit all runtimes alike and the per-round ratios are comparable. Writes the raw
results to bench/peers/results/<arch>_<UTC time>.json and prints the summary table.
"""
import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)

from peer_common import load_f32, output_errors  # noqa: E402

RUNTIMES = ["ffvo_int8", "ffvo_int8_noamx", "ffvo_f32", "ort_int8", "ort_f32", "ov_int8", "ov_f32", "torch_f32"]


def sh(cmd, **kw):
    print("+ " + " ".join(cmd), flush=True)
    return subprocess.run(cmd, check=True, **kw)


def setup(a, work):
    py = sys.executable
    if not os.path.exists(os.path.join(work, "onnx_f32", "model.onnx")):
        cmd = [py, os.path.join(HERE, "export_models.py"), "--arch", a.arch, "--work", work,
               "--frames", str(a.frames)]
        if a.ckpt:
            cmd += ["--ckpt", a.ckpt, "--pose-ckpt", a.pose_ckpt]
        sh(cmd)
    s = json.load(open(os.path.join(work, "setup.json")))
    for prec in ("f32", "int8"):
        blob = os.path.join(work, f"ffvo_{prec}.ffvo")
        if not os.path.exists(blob):
            cmd = [a.ffvo, "convert", s["ckpt"], "--out", blob, "--precision", prec, "--packed"]
            if s["pose_ckpt"]:
                cmd += ["--pose-decoder", s["pose_ckpt"]]
            sh(cmd)
    if not os.path.exists(os.path.join(work, "quantize.json")):
        sh([py, os.path.join(HERE, "quantize_models.py"), "--work", work, "--skip", a.quantize_skip])
    return s


def machine():
    m = {"host": platform.node(), "nproc": os.cpu_count(), "loadavg": os.getloadavg()}
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                m["cpu"] = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    p = subprocess.run(["pgrep", "-fa", "train_stage"], capture_output=True, text=True)
    m["training_job_running"] = bool(p.stdout.strip())
    return m


def run_worker(a, work, rt, threads, dump):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), MKL_NUM_THREADS=str(threads),
               OPENBLAS_NUM_THREADS=str(threads), FFVO_THREADS=str(threads))
    cmd = [sys.executable, os.path.join(HERE, "worker.py"), "--runtime", rt, "--work", work,
           "--threads", str(threads), "--warmup", str(a.warmup), "--iters", str(a.iters),
           "--dump", dump, "--ffvo", a.ffvo]
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("{")]
    if p.returncode != 0 or not lines:
        return {"runtime": rt, "threads": threads,
                "error": f"worker exit {p.returncode}: {p.stderr.strip()[-3000:]}"}
    r = json.loads(lines[-1])
    r["wall_s"] = time.time() - t0
    return r


def summarize(runs, ref):
    """Per (runtime, threads): times over all rounds, RSS, errors, and the per-round speed of
    ffvo relative to this runtime (this runtime's median / ffvo's median of the same precision)."""
    by = {}
    for rnd, rr in enumerate(runs):
        for r in rr:
            by.setdefault((r["runtime"], r["threads"]), []).append((rnd, r))
    out = []
    for (rt, th), lst in sorted(by.items(), key=lambda kv: (kv[0][1], RUNTIMES.index(kv[0][0]))):
        ok = [r for _, r in lst if "error" not in r]
        row = {"runtime": rt, "threads": th}
        if not ok:
            row["error"] = lst[-1][1]["error"]
            out.append(row)
            continue
        pf = [v for r in ok for v in r["per_frame_ms"]]
        cpu = [v for r in ok for v in r.get("per_frame_cpu_ms", [])]
        if cpu:
            row["per_frame_cpu_ms_median"] = statistics.median(cpu)
        row.update(per_frame_ms_median=statistics.median(pf), per_frame_ms_min=min(pf),
                   peak_rss_mib=max(r["peak_rss_mib"] for r in ok),
                   load_s=statistics.median(r["load_s"] for r in ok), errors=ok[-1].get("errors", {}))
        ours = "ffvo_int8" if "int8" in rt else "ffvo_f32"
        ratios, cpu_ratios = [], []
        for rnd, r in lst:
            mine = next((x for x in runs[rnd] if x["runtime"] == ours and x["threads"] == th
                         and "error" not in x), None)
            if mine and "error" not in r:
                ratios.append(statistics.median(r["per_frame_ms"]) / statistics.median(mine["per_frame_ms"]))
                if r.get("per_frame_cpu_ms") and mine.get("per_frame_cpu_ms"):
                    cpu_ratios.append(statistics.median(r["per_frame_cpu_ms"]) /
                                      max(statistics.median(mine["per_frame_cpu_ms"]), 1e-9))
        if ratios:
            row["ffvo_speedup_vs_this"] = statistics.median(ratios)
            row["ffvo_speedup_per_round"] = ratios
        if cpu_ratios:
            row["ffvo_cpu_speedup_vs_this"] = statistics.median(cpu_ratios)
        out.append(row)
    return out


def goal_check(rows):
    res = {}
    for th in sorted({r["threads"] for r in rows}):
        rs = {r["runtime"]: r for r in rows if r["threads"] == th and "error" not in r}
        for prec, need in (("int8", 1.5), ("f32", 1.0)):
            ours = rs.get("ffvo_" + prec)
            peers = [r for k, r in rs.items() if not k.startswith("ffvo") and k.endswith(prec)]
            if not ours or not peers:
                continue
            best = min(peers, key=lambda r: r["per_frame_ms_median"])
            e_o, e_b = ours["errors"], best["errors"]
            acc = (e_o.get("points_rel", 1) <= e_b.get("points_rel", 0) and
                   e_o.get("pose_rot_deg_mean", 1) <= e_b.get("pose_rot_deg_mean", 0))
            sp = best.get("ffvo_speedup_vs_this", 0)
            res[f"{prec}_threads{th}"] = {
                "fastest_peer": best["runtime"], "speedup": sp, "goal": need,
                "speed_met": sp >= need, "accuracy_equal_or_better": acc,
                "met": sp >= need and (acc or prec == "f32")}
    return res


def fmt_table(rows):
    hdr = ("| runtime | threads | ms/frame median | min | CPU ms/frame | peak RSS MiB | "
           "ffvo speed-up vs it (wall, CPU) | points rel err | pose rot err deg (mean) | pose trans rel err |")
    lines = [hdr, "|" + "---|" * 10]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['runtime']} | {r['threads']} | failed: {r['error'][:200]} ||||||||")
            continue
        e = r["errors"]
        lines.append(f"| {r['runtime']} | {r['threads']} | {r['per_frame_ms_median']:.1f} | "
                     f"{r['per_frame_ms_min']:.1f} | {r.get('per_frame_cpu_ms_median', float('nan')):.1f} | "
                     f"{r['peak_rss_mib']:.0f} | {r.get('ffvo_speedup_vs_this', float('nan')):.2f}, "
                     f"{r.get('ffvo_cpu_speedup_vs_this', float('nan')):.2f} | {e.get('points_rel', 0):.2e} | "
                     f"{e.get('pose_rot_deg_mean', 0):.3f} | {e.get('pose_trans_rel', 0):.2e} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--arch", choices=["small", "full"], required=True)
    ap.add_argument("--work", default="")
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--warmup", type=int, default=1)
    ap.add_argument("--iters", type=int, default=3)
    ap.add_argument("--runtimes", default=",".join(RUNTIMES))
    ap.add_argument("--ffvo", default=os.path.join(REPO, "build-peers", "tools", "ffvo"))
    ap.add_argument("--ckpt", default="")
    ap.add_argument("--pose-ckpt", default="")
    ap.add_argument("--quantize-skip", default="",
                    help="quantize_models.py steps to skip: ort (ORT dynamic int8), ov (OpenVINO "
                         "IR and int8), ov_int8 (NNCF only; at full size it runs for hours here)")
    ap.add_argument("--tag", default="")
    a = ap.parse_args()
    a.ffvo = os.path.abspath(a.ffvo)
    work = os.path.abspath(a.work or os.path.join(REPO, "build-peers", "work", a.arch))
    os.makedirs(work, exist_ok=True)
    s = setup(a, work)
    ref = load_f32(os.path.join(work, "ref_torch_f32.safetensors"))
    threads = [int(x) for x in a.threads.split(",")]
    rts = a.runtimes.split(",")
    started = datetime.datetime.utcnow()
    m0 = machine()
    runs = []
    os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
    name = f"{a.arch}{('_' + a.tag) if a.tag else ''}_{started.strftime('%Y%m%dT%H%M%SZ')}.json"
    path = os.path.join(HERE, "results", name)
    partial = os.path.join(work, "partial_" + name)  # every finished worker, in case the run is cut
    for rnd in range(a.rounds):
        rr = []
        for th in threads:
            for rt in rts:
                dump = os.path.join(work, f"out_{rt}_t{th}.safetensors")
                if os.path.exists(dump):
                    os.remove(dump)
                r = run_worker(a, work, rt, th, dump)
                if "error" not in r:
                    r["errors"] = output_errors(ref, load_f32(dump))
                print(json.dumps({k: r.get(k) for k in ("runtime", "threads", "per_frame_ms",
                                                        "peak_rss_mib", "errors", "error", "loadavg_end")}),
                      flush=True)
                rr.append(r)
                with open(partial, "w") as f:
                    json.dump(runs + [rr], f)
        runs.append(rr)
    rows = summarize(runs, ref)
    res = {"arch": a.arch, "setup": s, "started_utc": started.isoformat() + "Z",
           "finished_utc": datetime.datetime.utcnow().isoformat() + "Z",
           "machine_start": m0, "machine_end": machine(),
           "quantize": json.load(open(os.path.join(work, "quantize.json"))),
           "settings": {"threads": threads, "rounds": a.rounds, "warmup": a.warmup, "iters": a.iters},
           "command": " ".join(sys.argv), "summary": rows, "goals": goal_check(rows), "runs": runs}
    with open(path + ".tmp", "w") as f:
        json.dump(res, f, indent=1)
    os.replace(path + ".tmp", path)
    print(fmt_table(rows))
    print(json.dumps(res["goals"], indent=1))
    print("wrote", path)


if __name__ == "__main__":
    main()

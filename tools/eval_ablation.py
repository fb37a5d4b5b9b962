#!/usr/bin/env python3
"""The paper's pose-head ablation at small scale, through the product itself (issue 6 §3).

For every held-out sequence (KITTI-like folders with poses.txt, e.g. from `ffvo synth --split test`):
  ffvo      the shipped model in long mode (chunks + Sim(3) post-optimization), FFVO pose decoder
  pi3       the same blob and the same frozen backbone, pi3's camera head (`ffvo run --pose-head pi3`)
  ffvo_int8 / pi3_int8   the same with the int8 blob (when --int8 is given)
  constvel  constant velocity: a straight line at constant speed, heading along the motion
  identity  the camera never moves
and `ffvo eval` of each against the ground truth: ATE = APE translation RMSE after a Sim(3) Umeyama
fit, RPE at delta = 1 frame (translation RMSE in metres after the same fit, rotation RMSE in degrees).

The two baselines carry no rotation and (constvel) collinear positions, for which Umeyama is
degenerate, so they are written already at their Sim(3) optimum: constvel's line p0 + v*t is the
least-squares fit to the ground-truth centres (any similarity transform of a constant-velocity line is
another such line, so this is the best Sim(3) alignment can reach), identity sits at their centroid
(the limit s -> 0 of Sim(3) alignment). Both are then evaluated with --align none.

  python3 tools/eval_ablation.py --data out/synth_test --f32 models/ffvo_small_f32.ffvo \
      --int8 models/ffvo_small_int8.ffvo --out out/ablation --json docs/data/ablation.json

Only the standard library: runs with any python3.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time



def read_kitti(path):
    rows = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            v = line.split()
            if not v:
                continue
            if len(v) != 12:
                sys.exit(f"eval_ablation: {path}:{n}: expected 12 numbers, got {len(v)}")
            rows.append([float(x) for x in v])
    if len(rows) < 3:
        sys.exit(f"eval_ablation: {path}: fewer than 3 poses")
    return rows


def write_kitti(path, rows):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        for r in rows:
            f.write(" ".join(f"{x:.9e}" for x in r) + "\n")
    os.replace(tmp, path)


def pose_row(rot, pos):
    return [rot[0][0], rot[0][1], rot[0][2], pos[0],
            rot[1][0], rot[1][1], rot[1][2], pos[1],
            rot[2][0], rot[2][1], rot[2][2], pos[2]]


def heading_rotation(v):
    """Camera-to-world rotation whose optical axis (+z) points along v, x horizontal (y down)."""
    n = math.sqrt(sum(c * c for c in v)) or 1.0
    z = [c / n for c in v]
    up = [0.0, -1.0, 0.0]                      # KITTI/OpenCV camera: y points down
    x = [up[1] * z[2] - up[2] * z[1], up[2] * z[0] - up[0] * z[2], up[0] * z[1] - up[1] * z[0]]
    nx = math.sqrt(sum(c * c for c in x))
    if nx < 1e-9:                              # moving vertically: any horizontal x will do
        x = [1.0, 0.0, 0.0]
    else:
        x = [c / nx for c in x]
    y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]]
    return [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]


def baselines(gt_rows):
    """(constvel rows, identity rows), each at its Sim(3) optimum (see the module docstring)."""
    centres = [(r[3], r[7], r[11]) for r in gt_rows]
    n = len(centres)
    tm = (n - 1) / 2.0
    stt = sum((t - tm) ** 2 for t in range(n))
    mean = [sum(c[k] for c in centres) / n for k in range(3)]
    vel = [sum((t - tm) * centres[t][k] for t in range(n)) / stt for k in range(3)]
    rot = heading_rotation(vel)
    constvel = [pose_row(rot, [mean[k] + vel[k] * (t - tm) for k in range(3)]) for t in range(n)]
    eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    identity = [pose_row(eye, mean) for _ in range(n)]
    return constvel, identity


def run(cmd, log):
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    if r.returncode:
        sys.exit(f"eval_ablation: command failed ({r.returncode}), see {log}:\n  " + " ".join(cmd))


def evaluate(ffvo, gt, est, out_json, align):
    run([ffvo, "eval", gt, est, "--format", "kitti", "--align", align, "--no-kitti", "--json", out_json],
        out_json + ".log")
    with open(out_json) as f:
        d = json.load(f)
    rpe = d["rpe"][0]
    return {"ate_m": d["ape"]["rmse"], "ate_pct_path": d["ape_rmse_percent_of_path"],
            "rpe_trans_m": rpe["trans_m"]["rmse"], "rpe_rot_deg": rpe["rot_deg"]["rmse"],
            "path_m": d["path_length_m"]}


def run_model(a, ffvo, seq, blob, head, out_dir):
    if not (a.reuse and os.path.isfile(os.path.join(out_dir, "poses_kitti.txt"))):
        cmd = [ffvo, "run", seq, "--model", blob, "--out", out_dir, "--pose-head", head,
               "--threads", str(a.threads), "--quiet"] + run_opts(a)
        t0 = time.time()
        os.makedirs(out_dir, exist_ok=True)
        run(cmd, out_dir + ".log")
        with open(out_dir + ".time", "w") as f:
            f.write(f"{time.time() - t0:.2f}\n")
    return os.path.join(out_dir, "poses_kitti.txt")


def run_opts(a):
    o = ["--width", str(a.width), "--chunk", str(a.chunk), "--overlap", str(a.overlap), "--no-map"]
    return o + (["--no-loops"] if a.no_loops else [])


def mean(xs):
    return sum(xs) / len(xs)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="folder of held-out sequence folders (each with poses.txt)")
    ap.add_argument("--f32", required=True, help="f32 blob of the model")
    ap.add_argument("--int8", help="int8 blob of the same model")
    ap.add_argument("--out", required=True, help="output folder for the runs")
    ap.add_argument("--ffvo", default=os.path.join("build", "tools", "ffvo"))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--width", type=int, default=224, help="network input width")
    ap.add_argument("--chunk", type=int, default=24, help="frames per chunk")
    ap.add_argument("--overlap", type=int, default=12, help="frames shared by consecutive chunks")
    ap.add_argument("--no-loops", action="store_true", help="no loop closure")
    ap.add_argument("--json", help="write the summary JSON here")
    ap.add_argument("--reuse", action="store_true", help="keep runs whose poses_kitti.txt already exists")
    ap.add_argument("--check", action="store_true", help="exit 1 when a goal of issue 6 is not met")
    a = ap.parse_args()

    seqs = sorted(d for d in os.listdir(a.data) if os.path.isfile(os.path.join(a.data, d, "poses.txt")))
    if len(seqs) < 1:
        sys.exit(f"eval_ablation: {a.data}: no sequence folders with poses.txt")
    models = [("ffvo", a.f32, "ffvo"), ("pi3", a.f32, "pi3")]
    if a.int8:
        models += [("ffvo_int8", a.int8, "ffvo"), ("pi3_int8", a.int8, "pi3")]
    methods = [m[0] for m in models] + ["constvel", "identity"]
    per_seq = {}
    for s in seqs:
        seq = os.path.join(a.data, s)
        gt = os.path.join(seq, "poses.txt")
        od = os.path.join(a.out, s)
        os.makedirs(od, exist_ok=True)
        res = {}
        for name, blob, head in models:
            est = run_model(a, a.ffvo, seq, blob, head, os.path.join(od, name))
            res[name] = evaluate(a.ffvo, gt, est, os.path.join(od, name + "_eval.json"), "sim3")
        cv, ident = baselines(read_kitti(gt))
        for name, rows in (("constvel", cv), ("identity", ident)):
            est = os.path.join(od, name + ".txt")
            write_kitti(est, rows)
            res[name] = evaluate(a.ffvo, gt, est, os.path.join(od, name + "_eval.json"), "none")
        per_seq[s] = res
        print(f"{s}: " + "  ".join(f"{m} {res[m]['ate_m']:.3f}" for m in methods), flush=True)

    summary = {"sequences": seqs, "run_options": run_opts(a), "per_sequence": per_seq, "mean": {}}
    for m in methods:
        summary["mean"][m] = {k: mean([per_seq[s][m][k] for s in seqs])
                              for k in ("ate_m", "ate_pct_path", "rpe_trans_m", "rpe_rot_deg")}
    mm = summary["mean"]
    goals = {
        "ffvo_vs_pi3_ate_gain": 1.0 - mm["ffvo"]["ate_m"] / mm["pi3"]["ate_m"],
        "ffvo_beats_constvel": mm["ffvo"]["ate_m"] < mm["constvel"]["ate_m"],
        "pi3_beats_constvel": mm["pi3"]["ate_m"] < mm["constvel"]["ate_m"],
        "ffvo_wins_per_sequence": sum(per_seq[s]["ffvo"]["ate_m"] < per_seq[s]["pi3"]["ate_m"] for s in seqs),
    }
    if a.int8:
        goals["int8_over_f32_ate"] = mm["ffvo_int8"]["ate_m"] / mm["ffvo"]["ate_m"]
    summary["goals"] = goals

    print("\nmean over %d sequences" % len(seqs))
    print(f"{'method':<10} {'ATE m':>9} {'ATE %path':>10} {'RPE t m':>9} {'RPE r deg':>10}")
    for m in methods:
        r = mm[m]
        print(f"{m:<10} {r['ate_m']:9.4f} {r['ate_pct_path']:10.3f} {r['rpe_trans_m']:9.4f} {r['rpe_rot_deg']:10.4f}")
    ok = goals["ffvo_vs_pi3_ate_gain"] >= 0.20 and goals["ffvo_beats_constvel"] and goals["pi3_beats_constvel"]
    print(f"\nFFVO vs pi3 head ATE: {100 * goals['ffvo_vs_pi3_ate_gain']:.1f}% lower (goal >= 20%), "
          f"FFVO better on {goals['ffvo_wins_per_sequence']}/{len(seqs)} sequences")
    print(f"both beat constant velocity: ffvo {goals['ffvo_beats_constvel']}, pi3 {goals['pi3_beats_constvel']}")
    if a.int8:
        r = goals["int8_over_f32_ate"]
        ok = ok and r <= 1.05
        print(f"int8 / f32 ATE (FFVO head): {r:.4f} (goal <= 1.05)")
    if a.json:
        os.makedirs(os.path.dirname(os.path.abspath(a.json)), exist_ok=True)
        tmp = a.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump(summary, f, indent=1)
        os.replace(tmp, a.json)
    if a.check and not ok:
        sys.exit(1)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The shipped model on real frames, with three anchors beside it (issue 20 §1).

On a KITTI-layout sequence with ground truth (image_0/ or image_2/, poses.txt, calib.txt,
times.txt; e.g. ../shared/data/real/kitti07_frames_0000_0159), over the frames [--start, --end):
  ffvo_int8, ffvo_f32   `ffvo run` with the FFVO pose decoder (int8 and f32 blobs)
  pi3_int8, pi3_f32     the same blobs with pi3's camera head (`--pose-head pi3`)
  identity              the camera never moves (written at its Sim(3) optimum, the centroid)
  oracle_line           the least-squares constant-velocity line through the ground-truth centres
  orb_vo                textbook monocular VO: OpenCV ORB features, 5-point essential matrix with
                        RANSAC, recoverPose, with the sequence's calibration (P0 or P2 of calib.txt);
                        every step has unit length (monocular: no scale), Sim(3)-aligned like the rest
and `ffvo eval` of each against the ground truth of the same frames: ATE = APE translation RMSE
after a Sim(3) Umeyama fit, RPE at delta = 1 frame after the same fit (identity and the oracle
line are degenerate for Umeyama and evaluated at their optimum with --align none, as in
tools/eval_ablation.py, whose helpers this script uses).

The run flags (--width, --chunk, --overlap, --conf) are passed to `ffvo run` only when given here;
otherwise `ffvo run` picks them itself (the model's own defaults, from the blob). What each run
used is read back from its manifest.json.

  /usr/bin/python3 tools/eval_real.py --data ../shared/data/real/kitti07_frames_0000_0159 \
      --out out/real --json docs/data/real_kitti07.json

--check FILE compares every method's ATE and RPE with a documented run (a --json of this script):
exit 1 when a figure leaves max(floor, --rel-tol x documented), the floor being --abs-tol metres
for ATE and 0.05 m / 0.05 degrees for RPE. Needs python3-opencv (cv2)
and numpy (Debian: tools/install_deps.sh).
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from eval_ablation import baselines, evaluate, read_kitti, write_kitti  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODELS = ("ffvo_int8", "pi3_int8", "ffvo_f32", "pi3_f32")
ANCHORS = ("identity", "oracle_line", "orb_vo")
METRICS = ("ate_m", "rpe_trans_m", "rpe_rot_deg")


def fail(msg):
    sys.exit(f"eval_real: {msg}")


def image_folder(seq):
    for cam, p in (("image_2", "P2"), ("image_0", "P0")):
        d = os.path.join(seq, cam)
        if os.path.isdir(d):
            return d, p
    fail(f"{seq}: no image_2/ or image_0/ folder")


def read_intrinsics(path, key):
    """K (3x3 rows) from the 3x4 projection `key` of a KITTI calib.txt."""
    try:
        with open(path) as f:
            for n, line in enumerate(f, 1):
                name, _, rest = line.partition(":")
                if name.strip() != key:
                    continue
                v = rest.split()
                if len(v) != 12:
                    fail(f"{path}:{n}: {key} has {len(v)} numbers, expected 12")
                p = [float(x) for x in v]
                return [[p[0], p[1], p[2]], [p[4], p[5], p[6]], [p[8], p[9], p[10]]]
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    fail(f"{path}: no {key} line")


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def orb_vo(frames, K, log):
    """Camera-to-world 3x4 rows, one per frame: each step from the essential matrix between
    consecutive frames (unit length; a step with too few inliers repeats the previous one)."""
    import cv2
    import numpy as np
    Km = np.array(K, dtype=np.float64)
    orb = cv2.ORB_create(nfeatures=3000)
    bf = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=True)
    pose = np.eye(4)
    rows = [pose[:3].reshape(-1).tolist()]
    prev = None
    last_step = np.eye(4)
    weak = 0
    for i, path in enumerate(frames):
        img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
        if img is None:
            fail(f"{path}: cannot read the image")
        kp, des = orb.detectAndCompute(img, None)
        if prev is not None:
            step = None
            if des is not None and prev[1] is not None and len(kp) >= 8:
                m = bf.match(prev[1], des)
                if len(m) >= 8:
                    p1 = np.float64([prev[0][x.queryIdx].pt for x in m])
                    p2 = np.float64([kp[x.trainIdx].pt for x in m])
                    E, mask = cv2.findEssentialMat(p1, p2, Km, method=cv2.RANSAC, prob=0.999, threshold=1.0)
                    if E is not None and E.shape == (3, 3):
                        n_in, R, t, _ = cv2.recoverPose(E, p1, p2, Km, mask=mask)
                        if n_in >= 20:
                            # recoverPose: x2 = R x1 + t (frame i-1 -> frame i); the camera moves by the inverse.
                            T = np.eye(4)
                            T[:3, :3] = R
                            T[:3, 3] = t.ravel() / (np.linalg.norm(t) or 1.0)
                            step = np.linalg.inv(T)
            if step is None:
                weak += 1
                step = last_step
            pose = pose @ step
            last_step = step
            rows.append(pose[:3].reshape(-1).tolist())
        prev = (kp, des)
    log.write(f"orb_vo: {len(frames)} frames, {weak} step(s) without a usable essential matrix\n")
    return rows


def run_model(a, name, blob, head, gt_window, out_dir):
    cmd = [a.ffvo, "run", a.data, "--model", blob, "--out", out_dir, "--pose-head", head,
           "--start", str(a.start), "--end", str(a.end), "--threads", str(a.threads), "--no-map"]
    for flag in ("width", "chunk", "overlap", "conf"):
        if getattr(a, flag) is not None:
            cmd += ["--" + flag, str(getattr(a, flag))]
    os.makedirs(out_dir, exist_ok=True)
    t0 = time.time()
    with open(out_dir + ".log", "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    if r.returncode:
        fail(f"{name}: ffvo run failed ({r.returncode}), see {out_dir}.log:\n  " + " ".join(cmd))
    with open(os.path.join(out_dir, "manifest.json")) as f:
        man = json.load(f)
    res = evaluate(a.ffvo, gt_window, os.path.join(out_dir, "poses_kitti.txt"), out_dir + "_eval.json", "sim3")
    res["seconds"] = round(time.time() - t0, 2)
    res["network_input"] = man["network_input"]
    res["chunk"] = man["chunk_size"]
    res["overlap"] = man["overlap"]
    res["command"] = " ".join(cmd)
    return res


def check(summary, ref_path, abs_tol, rel_tol):
    with open(ref_path) as f:
        ref = json.load(f)
    bad = []
    for m in MODELS + ANCHORS:
        if m not in summary["results"]:
            continue
        if m not in ref["results"]:
            bad.append(f"{m}: not in {ref_path}")
            continue
        for k in METRICS:
            got, want = summary["results"][m][k], ref["results"][m][k]
            floor = {"ate_m": abs_tol, "rpe_trans_m": 0.05, "rpe_rot_deg": 0.05}[k]  # m, m, degrees
            tol = max(floor, rel_tol * abs(want))
            ok = abs(got - want) <= tol
            print(f"check {m:<12} {k:<12} {got:9.4f} documented {want:9.4f} (tol {tol:.3f}) {'ok' if ok else 'FAIL'}")
            if not ok:
                bad.append(f"{m} {k} {got:.4f} vs documented {want:.4f}")
    if bad:
        fail("figures outside the bounds of " + ref_path + ":\n  " + "\n  ".join(bad))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="KITTI-layout sequence folder with poses.txt and calib.txt")
    ap.add_argument("--int8", default=os.path.join(ROOT, "models", "ffvo_small_int8.ffvo"))
    ap.add_argument("--f32", default=os.path.join(ROOT, "models", "ffvo_small_f32.ffvo"))
    ap.add_argument("--out", required=True, help="output folder for the runs")
    ap.add_argument("--ffvo", default=os.path.join(ROOT, "build", "tools", "ffvo"))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--start", type=int, default=0, help="first frame")
    ap.add_argument("--end", type=int, default=-1, help="one past the last frame (-1: all)")
    ap.add_argument("--width", type=int, help="ffvo run --width (default: the model's)")
    ap.add_argument("--chunk", type=int, help="ffvo run --chunk (default: the model's)")
    ap.add_argument("--overlap", type=int, help="ffvo run --overlap (default: the model's)")
    ap.add_argument("--conf", type=float, help="ffvo run --conf (default: the model's)")
    ap.add_argument("--skip", default="", help="comma-separated methods to leave out (e.g. ffvo_f32,pi3_f32)")
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--check", help="documented results (a --json of this script) to compare with")
    ap.add_argument("--abs-tol", type=float, default=0.5, help="--check: ATE bound in metres")
    ap.add_argument("--rel-tol", type=float, default=0.10, help="--check: bound as a fraction of the figure")
    a = ap.parse_args()

    for p in (a.ffvo, a.int8, a.f32):
        if not os.path.isfile(p):
            fail(f"{p}: no such file")
    gt_path = os.path.join(a.data, "poses.txt")
    gt_all = read_kitti(gt_path)
    end = len(gt_all) if a.end < 0 else min(a.end, len(gt_all))
    if not 0 <= a.start < end - 2:
        fail(f"--start {a.start} --end {a.end}: fewer than 3 frames of {len(gt_all)}")
    a.end = end
    img_dir, proj = image_folder(a.data)
    frames = sorted(os.path.join(img_dir, f) for f in os.listdir(img_dir) if f.lower().endswith((".png", ".jpg")))
    if len(frames) != len(gt_all):
        fail(f"{img_dir}: {len(frames)} images for {len(gt_all)} ground-truth poses in {gt_path}")
    K = read_intrinsics(os.path.join(a.data, "calib.txt"), proj)
    skip = set(s for s in a.skip.split(",") if s)

    os.makedirs(a.out, exist_ok=True)
    gt_window = os.path.join(a.out, "gt.txt")
    write_kitti(gt_window, gt_all[a.start:a.end])
    blobs = {"int8": a.int8, "f32": a.f32}
    results = {}
    t_all = time.time()
    for m in MODELS:
        if m in skip:
            continue
        head, prec = m.split("_")
        results[m] = run_model(a, m, blobs[prec], head, gt_window, os.path.join(a.out, m))
        print(f"{m:<12} ATE {results[m]['ate_m']:7.3f} m  ({results[m]['network_input']}, chunk "
              f"{results[m]['chunk']}/{results[m]['overlap']}, {results[m]['seconds']:.1f} s)", flush=True)
    line, ident = baselines(gt_all[a.start:a.end])
    with open(os.path.join(a.out, "orb_vo.log"), "w") as log:
        t0 = time.time()
        vo = orb_vo(frames[a.start:a.end], K, log)
        vo_s = time.time() - t0
    for m, rows, align in (("identity", ident, "none"), ("oracle_line", line, "none"), ("orb_vo", vo, "sim3")):
        if m in skip:
            continue
        est = os.path.join(a.out, m + ".txt")
        write_kitti(est, rows)
        results[m] = evaluate(a.ffvo, gt_window, est, os.path.join(a.out, m + "_eval.json"), align)
        if m == "orb_vo":
            results[m]["seconds"] = round(vo_s, 2)
        print(f"{m:<12} ATE {results[m]['ate_m']:7.3f} m", flush=True)

    given = {k: getattr(a, k) for k in ("width", "chunk", "overlap", "conf") if getattr(a, k) is not None}
    summary = {
        "data": a.data, "frames": [a.start, a.end], "path_m": next(iter(results.values()))["path_m"],
        "run_flags": given or "the model's defaults", "cpu": cpu_name(), "threads": a.threads,
        "seconds": round(time.time() - t_all, 1), "results": results,
    }
    print(f"\nframes [{a.start}, {a.end}), path {summary['path_m']:.1f} m, flags: {summary['run_flags']}")
    print(f"{'method':<12} {'ATE m':>8} {'RPE t m':>9} {'RPE r deg':>10}")
    for m in MODELS + ANCHORS:
        if m in results:
            r = results[m]
            print(f"{m:<12} {r['ate_m']:8.3f} {r['rpe_trans_m']:9.4f} {r['rpe_rot_deg']:10.4f}")
    if a.json:
        os.makedirs(os.path.dirname(os.path.abspath(a.json)), exist_ok=True)
        tmp = a.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump(summary, f, indent=1)
            f.write("\n")
        os.replace(tmp, a.json)
    if a.check:
        check(summary, a.check, a.abs_tol, a.rel_tol)


if __name__ == "__main__":
    main()

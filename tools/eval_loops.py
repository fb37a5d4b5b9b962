#!/usr/bin/env python3
"""Scores loop closure of `ffvo run` drives against the renderer's revisit pairs.

usage: eval_loops.py --out TABLE.md [--json OUT.json] [--tol 10] [--min-gap 240] DRIVE...
  DRIVE = route:seed:SEQ_DIR:RUN_DIR   (SEQ_DIR from `ffvo synth`, RUN_DIR from `ffvo run`, with
          RUN_DIR/ate.json from `ffvo postopt RUN_DIR/chunks --gt ... --out RUN_DIR/postopt`)

Definitions (docs/long_horizon.md "Loop closure on rendered revisits"):
  true pair      a loop candidate (earlier e, later l) is true when SEQ_DIR/revisits.txt has a pair
                 (i, j) with |i - e| <= tol, |j - l| <= tol and overlap min(seen_by_i, seen_by_j)
                 >= 0.25: the two views really share their near scene.
  revisit        frames j with a pair (i, j), overlap >= 0.5 and j - i >= min-gap (the detector's
                 own gap: closer revisits are tied by the chunk chain), grouped into runs of
                 consecutive frames and cut into windows of at most 50 frames; a window is closed
                 when an accepted true loop has its later end inside it (+- tol).
  precision      true / all, over the detector's candidates (before verification) and over the
                 accepted loops (after); recall = revisit windows a true candidate (before) or an
                 accepted true loop (after) lands in.
Only the Python standard library is used.
"""
import argparse
import json
import math
import os
import sys

TRUE_OVERLAP = 0.25
REVISIT_OVERLAP = 0.5
WINDOW = 50


def fail(msg):
    sys.stderr.write("eval_loops: error: " + msg + "\n")
    sys.exit(1)


def read_revisits(path):
    pairs = []
    try:
        with open(path) as f:
            for n, line in enumerate(f, 1):
                if line.startswith("#") or not line.strip():
                    continue
                v = line.split()
                if len(v) != 4:
                    fail("%s:%d: expected 'i j seen_by_i seen_by_j'" % (path, n))
                pairs.append((int(v[0]), int(v[1]), min(float(v[2]), float(v[3]))))
    except OSError as e:
        fail("%s: %s" % (path, e.strerror))
    return pairs


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        fail("%s: %s" % (path, e.strerror))
    except ValueError as e:
        fail("%s: not JSON (%s)" % (path, e))


def is_true(e, l, by_later, tol):
    for j in range(l - tol, l + tol + 1):
        for i, ov in by_later.get(j, ()):
            if abs(i - e) <= tol and ov >= TRUE_OVERLAP:
                return True
    return False


def revisit_windows(pairs, min_gap, tol):
    frames = sorted({j for i, j, ov in pairs if ov >= REVISIT_OVERLAP and j - i >= min_gap})
    windows, start, prev = [], None, None
    for j in frames:
        if start is None or j - prev > tol or j - start >= WINDOW:
            if start is not None:
                windows.append((start, prev))
            start = j
        prev = j
    if start is not None:
        windows.append((start, prev))
    return windows


def score_drive(route, seed, seq, run, tol, min_gap):
    pairs = read_revisits(os.path.join(seq, "revisits.txt"))
    by_later = {}
    for i, j, ov in pairs:
        by_later.setdefault(j, []).append((i, ov))
    rep = read_json(os.path.join(run, "postopt.json"))
    ate = read_json(os.path.join(run, "ate.json"))
    loops = [l for l in rep.get("loops", []) if not l.get("injected")]
    cand = [(l["earlier"], l["later"], l["verdict"]) for l in loops]
    truth = [is_true(e, l, by_later, tol) for e, l, _ in cand]
    acc = [v == "accepted" for _, _, v in cand]
    windows = revisit_windows(pairs, min_gap, tol)

    def hits(select):
        n = 0
        for a, b in windows:
            if any(select[k] and truth[k] and a - tol <= cand[k][1] <= b + tol for k in range(len(cand))):
                n += 1
        return n

    d = {
        "route": route, "seed": seed, "frames": rep.get("frames"),
        "candidates": len(cand), "candidates_true": sum(truth),
        "accepted": sum(acc), "accepted_true": sum(1 for k in range(len(cand)) if acc[k] and truth[k]),
        "revisit_windows": len(windows),
        "windows_detected": hits([True] * len(cand)), "windows_closed": hits(acc),
        "ate_no_loops_m": ate["ate_odometry_m"], "ate_loops_m": ate["ate_optimized_m"],
        "path_m": ate["path_m"],
        "rejections": {},
    }
    d["accepted_false"] = d["accepted"] - d["accepted_true"]
    for (_, _, v), t in zip(cand, truth):
        if v != "accepted":
            key = ("true " if t else "false ") + v.split(" (")[0]
            d["rejections"][key] = d["rejections"].get(key, 0) + 1
    return d


def ratio(a, b):
    return "-" if b == 0 else "%.0f %%" % (100.0 * a / b)


def row(name, d):
    return "| %s | %d | %s | %s | %d | %s | %s | %d | %s | %.2f | %.2f |" % (
        name, d["revisit_windows"], ratio(d["candidates_true"], d["candidates"]) + " of %d" % d["candidates"],
        ratio(d["windows_detected"], d["revisit_windows"]), d["accepted"],
        ratio(d["accepted_true"], d["accepted"]), ratio(d["windows_closed"], d["revisit_windows"]),
        d["accepted_false"], "%.0f" % d["path_m"], d["ate_no_loops_m"], d["ate_loops_m"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--json")
    ap.add_argument("--tol", type=int, default=10)
    ap.add_argument("--min-gap", type=int, default=240)
    ap.add_argument("drives", nargs="+")
    a = ap.parse_args()
    drives = []
    for spec in a.drives:
        v = spec.split(":")
        if len(v) != 4:
            fail("drive '%s' is not route:seed:SEQ_DIR:RUN_DIR" % spec)
        drives.append(score_drive(v[0], v[1], v[2], v[3], a.tol, a.min_gap))
    keys = ["candidates", "candidates_true", "accepted", "accepted_true", "accepted_false",
            "revisit_windows", "windows_detected", "windows_closed"]

    def total(ds):
        t = {k: sum(d[k] for d in ds) for k in keys}
        t["path_m"] = sum(d["path_m"] for d in ds)
        # ATE over drives: root of the mean square (each drive's ATE is an RMSE already).
        for k in ("ate_no_loops_m", "ate_loops_m"):
            t[k] = math.sqrt(sum(d[k] ** 2 for d in ds) / len(ds))
        return t

    lines = ["| route | revisit windows | candidate precision | candidate recall | accepted | "
             "precision after verification | revisits closed | false loops accepted | path, m | "
             "ATE without loops, m | ATE with loops, m |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    routes = []
    for d in drives:
        if d["route"] not in routes:
            routes.append(d["route"])
    for r in routes:
        ds = [d for d in drives if d["route"] == r]
        lines.append(row("%s (seeds %s)" % (r, ", ".join(d["seed"] for d in ds)), total(ds)))
    lines.append(row("**all**", total(drives)))
    text = "\n".join(lines) + "\n"
    tmp = a.out + ".tmp.%d" % os.getpid()
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, a.out)
    if a.json:
        tmp = a.json + ".tmp.%d" % os.getpid()
        with open(tmp, "w") as f:
            json.dump({"drives": drives, "total": total(drives), "tol": a.tol, "min_gap": a.min_gap}, f, indent=1)
        os.replace(tmp, a.json)
    sys.stdout.write(text)
    for d in drives:
        if d["rejections"]:
            sys.stdout.write("%s seed %s rejected: %s\n" % (d["route"], d["seed"], json.dumps(d["rejections"])))


if __name__ == "__main__":
    main()

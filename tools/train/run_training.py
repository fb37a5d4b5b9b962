#!/usr/bin/python3
"""Run the whole training: stage A, then stage B, then the evaluation; resumable by re-running it.

  nohup /usr/bin/python3 tools/train/run_training.py --data out/synth_train \
      --ckpt-dir models/train_ckpt > models/train_ckpt/run.log 2>&1 &

Every stage is started with --resume, so after an interruption the same command continues from the last
saved state (stage_a_last.pt / stage_b_last.pt). The final combined checkpoint is copied to
--export (default models/ffvo_small.safetensors).
"""
import argparse
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
PY = sys.executable


EXIT_TIME_LIMIT = 3  # as train_common.EXIT_TIME_LIMIT


def run(args, accept_time_limit=False):
    print("+", " ".join(args), flush=True)
    r = subprocess.run(args)
    if r.returncode == EXIT_TIME_LIMIT and accept_time_limit:
        print("stage stopped by its time limit; continuing with what it exported", flush=True)
        return
    if r.returncode == EXIT_TIME_LIMIT:
        print("stage stopped by its time limit; re-run this command to continue", flush=True)
        sys.exit(EXIT_TIME_LIMIT)
    if r.returncode:
        sys.exit(f"{args[1]} failed with exit status {r.returncode}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", help="training sequences")
    ap.add_argument("--random", action="store_true", help="smoke run on random clips")
    ap.add_argument("--val-data", help="held-out sequences for eval_pose.py (default: skip the evaluation)")
    ap.add_argument("--holdout", nargs="*", default=[],
                    help="sequence names in --data kept out of training and evaluated (with --val-data unset)")
    ap.add_argument("--ckpt-dir", required=True)
    ap.add_argument("--steps-a", type=int, default=5000)
    ap.add_argument("--steps-b", type=int, default=2000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--max-minutes-a", type=float, default=0, help="time limit of stage A (0 = none)")
    ap.add_argument("--max-minutes-b", type=float, default=0, help="time limit of stage B (0 = none)")
    ap.add_argument("--accept-partial-a", action="store_true",
                    help="go on to stage B when stage A stops at its time limit (if stage A is resumed "
                         "later, delete stage_b_last.pt: its pose decoder fits the old backbone)")
    ap.add_argument("--export", default=os.path.join(HERE, "..", "..", "models", "ffvo_small.safetensors"))
    a = ap.parse_args()
    src = ["--random"] if a.random else ["--data", a.data]
    common = ["--ckpt-dir", a.ckpt_dir, "--threads", str(a.threads), "--resume"] + src
    if a.holdout:
        common += ["--holdout"] + a.holdout
    b_state = os.path.join(a.ckpt_dir, "stage_b_last.pt")
    if a.accept_partial_a and os.path.isfile(b_state):
        print(f"{b_state} exists: the stage-A backbone is final, skipping stage A", flush=True)
    else:
        run([PY, os.path.join(HERE, "train_stage_a.py"), "--steps", str(a.steps_a),
             "--max-minutes", str(a.max_minutes_a)] + common, a.accept_partial_a)
    backbone = os.path.join(a.ckpt_dir, "pi3_small.safetensors")
    run([PY, os.path.join(HERE, "train_stage_b.py"), "--backbone", backbone, "--steps", str(a.steps_b),
         "--max-minutes", str(a.max_minutes_b)] + common)
    final = os.path.join(a.ckpt_dir, "ffvo_small.safetensors")
    if a.export:
        os.makedirs(os.path.dirname(os.path.abspath(a.export)), exist_ok=True)
        tmp = a.export + ".tmp.copy"
        shutil.copyfile(final, tmp)
        os.replace(tmp, a.export)
        print(f"exported {a.export}", flush=True)
    if a.val_data or (a.holdout and a.data):
        ev = ["--data", a.val_data] if a.val_data else ["--data", a.data, "--sequences"] + a.holdout
        run([PY, os.path.join(HERE, "eval_pose.py"), "--model", final, "--threads", str(a.threads),
             "--out", os.path.join(a.ckpt_dir, "eval.json")] + ev)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""ffvo fleet batch mode: every drive of a manifest becomes one `ffvo run` task on a Ray cluster.

  ffvo_fleet.py run MANIFEST --out ROOT --model M.ffvo [--address auto|HOST:PORT|ray://HOST:10001|local]
                [--ffvo PATH] [--threads N] [--max-retries N] [--overhead-mib N]
  ffvo_fleet.py summary ROOT        (print the last run's table again)

Outputs: ROOT/<drive-id>/ (ffvo's poses, manifest.json, chunks/, metrics.json with gt;
fleet/ attempt logs; DONE.json written last), ROOT/summary.json and ROOT/summary.txt.
A rerun skips finished drives and resumes interrupted ones. Exit 0 when every drive is done
or skipped, 1 when any failed, 2 for bad arguments or a bad manifest. See docs/fleet.md.
"""
import argparse
import os
import shutil
import sys
import time
import uuid

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from fleetlib import drive_spec, markers, summary  # noqa: E402
from fleetlib.manifest import ManifestError, load_manifest  # noqa: E402
from fleetlib.resources import Estimator  # noqa: E402


def find_ffvo(arg):
    path = arg or os.environ.get("FFVO_BIN") or shutil.which("ffvo")
    if not path or not os.access(path, os.X_OK):
        raise ManifestError(f"ffvo binary not found ({arg or 'FFVO_BIN / PATH'}); pass --ffvo")
    return os.path.abspath(path)


def make_jobs(args, drives, ffvo, model, run_id):
    estimator = Estimator(ffvo, model, args.overhead_mib)
    model_id = drive_spec.model_identity(model)
    jobs = []
    for d in drives:
        dj = d.to_json()
        jobs.append({"drive": dj, "root": args.root, "model": model, "ffvo": ffvo,
                     "threads": args.threads, "settings": drive_spec.settings_hash(dj, model_id),
                     "declared": estimator.declare(dj, args.threads), "run_id": run_id})
    return jobs


def cmd_run(args):
    drives = load_manifest(args.manifest)
    ffvo = find_ffvo(args.ffvo)
    model = os.path.abspath(args.model)
    if not os.path.isfile(model):
        raise ManifestError(f"{model}: no such model blob")
    args.root = os.path.abspath(args.out)
    os.makedirs(args.root, exist_ok=True)
    run_id = f"{time.strftime('%Y%m%dT%H%M%S')}-{uuid.uuid4().hex[:6]}"
    t0 = time.time()
    jobs = make_jobs(args, drives, ffvo, model, run_id)
    # Finished drives are settled here without a task: a rerun of a 10,000-drive manifest
    # should not schedule 9,990 no-ops. (The task checks again, for two fleets racing.)
    results, todo = {}, []
    for job in jobs:
        done = markers.done_marker(os.path.join(args.root, job["drive"]["id"]))
        if done is not None and done.get("settings") == job["settings"]:
            results[job["drive"]["id"]] = dict(done, status="skipped")
        else:
            todo.append(job)
    print(f"ffvo_fleet: {len(drives)} drives, {len(drives) - len(todo)} finished before, "
          f"{len(todo)} to run; output {args.root}", file=sys.stderr, flush=True)
    engine_info = {"engine": "ray", "address": args.address}
    if todo:
        from fleetlib import engine
        ray = engine.connect(args.address)
        try:
            engine_info["nodes"] = sum(1 for n in ray.nodes() if n.get("Alive"))
            engine_info["cluster_cpus"] = ray.cluster_resources().get("CPU")
            engine_info["ray_version"] = ray.__version__
            results.update(engine.run_jobs(ray, todo, args.max_retries))
        finally:
            ray.shutdown()
    s = summary.build(args.root, drives, results, run_id, time.time() - t0, engine_info)
    sys.stdout.write(summary.write(args.root, s))
    return 0 if s["failed"] == 0 else 1


def cmd_summary(args):
    path = os.path.join(args.root, "summary.json")
    s = markers.read_json(path)
    if s is None:
        raise ManifestError(f"{path}: no summary (run the fleet first)")
    sys.stdout.write(summary.table(s))
    return 0 if s["failed"] == 0 else 1


def main(argv):
    p = argparse.ArgumentParser(prog="ffvo_fleet.py", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run every drive of MANIFEST as a task")
    r.add_argument("manifest")
    r.add_argument("--out", required=True, help="shared output root (ROOT/<drive-id>/)")
    r.add_argument("--model", required=True, help="weight blob (.ffvo), on shared storage")
    r.add_argument("--address", default="auto",
                   help="Ray cluster: auto (RAY_ADDRESS or the local node's cluster), HOST:PORT of "
                        "the head's GCS, ray://HOST:10001 (Ray Client), or local (start one here)")
    r.add_argument("--ffvo", default="", help="ffvo binary (default: FFVO_BIN or PATH), same path on every node")
    r.add_argument("--threads", type=int, default=1, help="ffvo --threads per drive = the task's num_cpus")
    r.add_argument("--max-retries", type=int, default=3, help="retries per drive after transient failures")
    r.add_argument("--overhead-mib", type=int, default=384,
                   help="memory declared on top of the model's chunk estimate (backend, map, render)")
    s = sub.add_parser("summary", help="print ROOT/summary.json as a table")
    s.add_argument("root")
    args = p.parse_args(argv)
    if args.cmd == "run" and (args.threads < 1 or args.max_retries < 0):
        p.error("--threads must be >= 1 and --max-retries >= 0")
    try:
        return cmd_run(args) if args.cmd == "run" else cmd_summary(args)
    except ManifestError as e:
        print(f"ffvo_fleet: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

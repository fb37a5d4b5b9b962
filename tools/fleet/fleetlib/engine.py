"""Ray as the engine: connect, submit one task per drive with its declared resources and
retries, and collect the results as they finish.

Retries: max_retries covers system failures (the worker process or its node died); with
retry_exceptions=[TransientDriveFailure, OSError] Ray also retries the task body's own
transient failures (ffvo killed by a signal, a shared-storage hiccup). Deterministic failures
(bad input) are returned as results, never raised, so they are never retried.
"""
import sys
import time

import fleetlib
from . import drive_task


def connect(address):
    import ray
    from ray import cloudpickle
    # Ship the task code by value: workers need no copy of tools/fleet on their PYTHONPATH,
    # only the ffvo binary, the model and the drives on shared storage.
    cloudpickle.register_pickle_by_value(fleetlib)
    kwargs = {"log_to_driver": False, "configure_logging": False}
    if address == "local":
        ray.init(include_dashboard=False, **kwargs)
    else:
        ray.init(address=address, **kwargs)
    return ray


def node_capacity(ray):
    """The largest CPU and memory offer among live nodes (a task needing more never starts)."""
    cpus, mem = 0.0, 0.0
    for n in ray.nodes():
        if n.get("Alive"):
            r = n.get("Resources", {})
            cpus, mem = max(cpus, r.get("CPU", 0.0)), max(mem, r.get("memory", 0.0))
    return cpus, mem


def _unschedulable(job, cpus, mem):
    d = job["declared"]
    if d["num_cpus"] > cpus or d["memory"] > mem:
        return (f"needs {d['num_cpus']} CPU / {d['memory'] / 2**20:.0f} MiB, the largest node offers "
                f"{cpus:g} CPU / {mem / 2**20:.0f} MiB: lower --threads or add bigger nodes")
    return None


def _failure_text(err):
    cause = getattr(err, "cause", None)
    return str(cause) if cause is not None else str(err).strip().splitlines()[-1]


def run_jobs(ray, jobs, max_retries, log=sys.stderr):
    """jobs: list of task inputs (drive_task.run_drive's `job`). Returns results by drive id."""
    cpus, mem = node_capacity(ray)
    remote = ray.remote(drive_task.run_drive)
    pending, results = {}, {}
    for job in jobs:
        drive_id = job["drive"]["id"]
        why = _unschedulable(job, cpus, mem)
        if why:
            results[drive_id] = {"id": drive_id, "status": "failed", "error": why, "attempts": 0}
            continue
        ref = remote.options(num_cpus=job["declared"]["num_cpus"], memory=job["declared"]["memory"],
                             max_retries=max_retries,
                             retry_exceptions=[drive_task.TransientDriveFailure, OSError],
                             scheduling_strategy="SPREAD", name=f"ffvo-run:{drive_id}").remote(job)
        pending[ref] = drive_id
    t0 = time.time()
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            drive_id = pending.pop(ref)
            try:
                res = ray.get(ref)
            except Exception as e:  # retries exhausted, or the task could not run at all
                res = {"id": drive_id, "status": "failed", "attempts": max_retries + 1,
                       "error": f"gave up after {max_retries + 1} attempts: {_failure_text(e)}"}
            results[drive_id] = res
            print(f"[{time.time() - t0:7.1f} s] {drive_id}: {res['status']}"
                  + (f" ({res.get('error')})" if res["status"] == "failed" else ""),
                  file=log, flush=True)
    return results

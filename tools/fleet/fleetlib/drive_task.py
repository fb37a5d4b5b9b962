"""The body of one drive's task, run on a worker node: skip a finished drive, resume an
interrupted one, run `ffvo run`, and classify its exit.

Exit classification: ffvo exits 1 for bad input (unreadable frame, bad ground truth, corrupt
blob: ffvo::Error, deterministic - the same input fails the same way on any node) and 2 for bad
flags; those fail the drive at once with ffvo's own message (FAILED.json). Anything else - killed
by a signal (OOM killer, preemption, an operator), 130 (interrupted), a crash - raises
TransientDriveFailure, which the engine retries; the retry resumes from the committed chunks.
"""
import ctypes
import os
import signal
import socket
import subprocess
import time

from . import drive_spec, markers

BAD_INPUT_EXITS = (1, 2)
PR_SET_PDEATHSIG = 1


class TransientDriveFailure(Exception):
    """A failure worth retrying (the engine's retry_exceptions lists exactly this type)."""


def _die_with_worker():
    # If the worker process dies, its ffvo must not go on writing next to the retry's.
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except OSError:
        pass


def _node_name():
    try:
        import ray  # only present on a Ray worker; the task body runs without it in tests
        return f"{socket.gethostname()}/{ray.get_runtime_context().get_node_id()[:8]}"
    except Exception:
        return socket.gethostname()


def _error_lines(log_path, limit=3):
    try:
        with open(log_path, errors="replace") as f:
            lines = [line.strip() for line in f if line.strip()]
    except OSError:
        return ""
    errs = [line for line in lines if "error" in line.lower()]
    return " | ".join((errs or lines)[-limit:])


def _rmse(metrics, key):
    m = (metrics or {}).get(key)
    return m.get("rmse") if isinstance(m, dict) else None


def _outcome(drive_dir):
    """Frames, chunks and metrics of a finished run, from the files ffvo wrote."""
    run = markers.read_json(os.path.join(drive_dir, "manifest.json")) or {}
    chunks = markers.read_json(os.path.join(drive_dir, "chunks", "manifest.json")) or {}
    metrics = markers.read_json(os.path.join(drive_dir, "metrics.json"))
    seq = [c for c in chunks.get("chunks", []) if c.get("kind") == "chunk"]
    with open(os.path.join(drive_dir, "poses_kitti.txt")) as f:
        pose_lines = sum(1 for line in f if line.strip())
    return {"frames": run.get("summary", {}).get("frames"), "poses": pose_lines,
            "chunks": len(seq), "resumed_chunks": run.get("resumed_chunks", 0),
            "peak_rss_mib": run.get("peak_rss_mib"),
            "ate_m": _rmse(metrics, "ate_sim3_m"), "rpe_trans_m": _rmse(metrics, "rpe_trans_m_delta1"),
            "rpe_rot_deg": _rmse(metrics, "rpe_rot_deg_delta1")}


def _failed(drive_dir, job, message, exit_code, attempts):
    result = {"id": job["drive"]["id"], "status": "failed", "error": message, "exit": exit_code,
              "attempts": attempts, "settings": job["settings"], "node": _node_name()}
    markers.write_json_atomic(os.path.join(drive_dir, markers.FAILED), result)
    return result


def run_drive(job):
    """job: drive (Drive.to_json()), root, model, ffvo, threads, settings, declared, run_id."""
    drive = job["drive"]
    drive_dir = os.path.join(job["root"], drive["id"])
    fleet_dir = os.path.join(drive_dir, markers.FLEET_DIR)
    os.makedirs(fleet_dir, exist_ok=True)
    done = markers.done_marker(drive_dir)
    if done is not None:
        if done.get("settings") == job["settings"]:
            return dict(done, status="skipped")
        return _failed(drive_dir, job, f"{drive_dir} holds a finished run with other settings "
                       f"({done.get('settings')} != {job['settings']}); remove it or use another --out",
                       None, 0)
    spec_path = os.path.join(fleet_dir, "spec.json")
    previous = markers.read_json(spec_path) or {}
    has_chunks = os.path.isfile(os.path.join(drive_dir, "chunks", "manifest.json"))
    # Chunks of the same settings are resumed; chunks of other settings are started over
    # (ffvo without --resume writes a fresh chunk store).
    resume = has_chunks and previous.get("settings") == job["settings"]
    markers.write_json_atomic(spec_path, {"settings": job["settings"], "drive": drive,
                                          "model": job["model"]})
    attempt = markers.attempt_count(drive_dir) + 1
    log_path = os.path.join(fleet_dir, f"attempt-{attempt}.log")
    cmd = drive_spec.run_command(job["ffvo"], job["model"], drive_dir, drive, job["threads"], resume)
    node = _node_name()
    markers.append_attempt(drive_dir, {"event": "start", "attempt": attempt, "run_id": job["run_id"],
                                       "node": node, "resume": resume, "time": time.time(),
                                       "command": cmd})
    t0 = time.time()
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, preexec_fn=_die_with_worker)
        markers.write_json_atomic(os.path.join(fleet_dir, "ffvo.pid"),
                                  {"pid": proc.pid, "node": node, "attempt": attempt})
        try:
            rc = proc.wait()
        except BaseException:  # cancelled: take the child down with the task
            proc.kill()
            proc.wait()
            raise
    wall = time.time() - t0
    markers.append_attempt(drive_dir, {"event": "end", "attempt": attempt, "run_id": job["run_id"],
                                       "exit": rc, "wall_s": wall, "time": time.time()})
    if rc == 0:
        result = {"id": drive["id"], "status": "done", "attempts": attempt, "wall_s": wall,
                  "settings": job["settings"], "node": node, "resumed": resume,
                  "declared": job["declared"], "finished_at": time.time()}
        result.update(_outcome(drive_dir))
        markers.clear_failed(drive_dir)
        markers.write_json_atomic(os.path.join(drive_dir, markers.DONE), result)  # last
        return result
    why = f"killed by signal {-rc}" if rc < 0 else f"exit {rc}"
    message = _error_lines(log_path) or why
    if rc in BAD_INPUT_EXITS:
        return _failed(drive_dir, job, message, rc, attempt)
    raise TransientDriveFailure(f"{drive['id']}: ffvo {why} on attempt {attempt} ({node}); "
                                f"the retry resumes from the committed chunks. Last output: {message}")

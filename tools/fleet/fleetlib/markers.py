"""Per-drive markers under ROOT/<id>/: DONE.json (written last, atomically: a drive is finished
exactly when it exists) and FAILED.json (the last deterministic failure, for the summary).
Every write goes to a temporary name in the same folder and is renamed over the target, so a
reader on shared storage never sees half a file."""
import json
import os
import socket

DONE = "DONE.json"
FAILED = "FAILED.json"
FLEET_DIR = "fleet"  # attempt logs and the attempt journal


def write_json_atomic(path, obj):
    tmp = f"{path}.tmp.{socket.gethostname()}.{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=2, sort_keys=True)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        return None
    except (OSError, json.JSONDecodeError) as e:
        raise RuntimeError(f"{path}: unreadable marker ({e})") from None


def done_marker(drive_dir):
    return read_json(os.path.join(drive_dir, DONE))


def clear_failed(drive_dir):
    try:
        os.unlink(os.path.join(drive_dir, FAILED))
    except FileNotFoundError:
        pass


def append_attempt(drive_dir, record):
    """One JSON line per attempt (start and end). One task per drive runs at a time, so a plain
    append is enough; it is a journal for people, the markers are what the fleet trusts."""
    d = os.path.join(drive_dir, FLEET_DIR)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "attempts.jsonl"), "a") as f:
        f.write(json.dumps(record, sort_keys=True) + "\n")


def attempt_count(drive_dir):
    try:
        with open(os.path.join(drive_dir, FLEET_DIR, "attempts.jsonl")) as f:
            return sum(1 for line in f if '"event": "start"' in line)
    except FileNotFoundError:
        return 0

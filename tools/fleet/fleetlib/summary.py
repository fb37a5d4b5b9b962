"""One summary of a fleet run: ROOT/summary.json and the same as a text table (summary.txt)."""
import json
import os

from . import markers

COLUMNS = [("drive", "id", "{}"), ("status", "status", "{}"), ("tries", "attempts", "{}"),
           ("frames", "frames", "{}"), ("chunks", "chunks", "{}"), ("resumed", "resumed_chunks", "{}"),
           ("wall s", "wall_s", "{:.1f}"), ("ATE m", "ate_m", "{:.3f}"), ("RPE m", "rpe_trans_m", "{:.3f}"),
           ("RPE deg", "rpe_rot_deg", "{:.2f}"), ("mem MiB", "declared_mib", "{:.0f}"),
           ("RSS MiB", "peak_rss_mib", "{:.0f}"), ("node", "node", "{}")]


def _journal(drive_dir, run_id):
    """(attempts, wall seconds over them) of this fleet run, from the attempt journal."""
    path = os.path.join(drive_dir, markers.FLEET_DIR, "attempts.jsonl")
    starts, wall = 0, 0.0
    try:
        with open(path) as f:
            for line in f:
                rec = json.loads(line)
                if rec.get("run_id") != run_id:
                    continue
                starts += rec.get("event") == "start"
                wall += rec.get("wall_s", 0.0) if rec.get("event") == "end" else 0.0
    except (OSError, json.JSONDecodeError):
        pass
    return starts, wall


def build(root, drives, results, run_id, wall_s, engine_info):
    rows = []
    for d in drives:
        r = dict(results.get(d.id) or {"id": d.id, "status": "failed", "error": "no result"})
        attempts, spent = _journal(os.path.join(root, d.id), run_id)
        if r["status"] != "skipped":
            r["attempts"] = attempts
            r["total_wall_s"] = spent
        declared = r.get("declared") or {}
        r["declared_mib"] = declared.get("memory", 0) / 2**20 if declared else None
        r["path"] = d.path
        r["out"] = os.path.join(root, d.id)
        rows.append(r)
    count = {s: sum(r["status"] == s for r in rows) for s in ("done", "skipped", "failed")}
    ran = count["done"]
    return {"root": root, "run_id": run_id, "wall_s": wall_s, "engine": engine_info,
            "drives": len(rows), **count,
            "frames": sum(r.get("frames") or 0 for r in rows if r["status"] in ("done", "skipped")),
            "drives_per_hour": (ran * 3600.0 / wall_s) if ran and wall_s > 0 else None,
            "per_drive": rows}


def table(summary):
    cells = [[title for title, _, _ in COLUMNS]]
    for r in summary["per_drive"]:
        row = []
        for _, key, fmt in COLUMNS:
            v = r.get(key)
            row.append("-" if v is None or v == "" else fmt.format(v))
        cells.append(row)
    widths = [max(len(c[i]) for c in cells) for i in range(len(COLUMNS))]
    lines = ["  ".join(c[i].rjust(widths[i]) if i not in (0, 1, 12) else c[i].ljust(widths[i])
                       for i in range(len(COLUMNS))).rstrip() for c in cells]
    for r in summary["per_drive"]:
        if r["status"] == "failed":
            lines.append(f"failed {r['id']}: {r.get('error')}")
    dph = summary["drives_per_hour"]
    lines.append(f"{summary['drives']} drives: {summary['done']} done, {summary['skipped']} skipped "
                 f"(finished before), {summary['failed']} failed; {summary['frames']} frames; "
                 f"{summary['wall_s']:.1f} s wall" + (f"; {dph:.0f} drives/hour" if dph else ""))
    return "\n".join(lines) + "\n"


def write(root, summary):
    markers.write_json_atomic(os.path.join(root, "summary.json"), summary)
    text = table(summary)
    tmp = os.path.join(root, f"summary.txt.tmp.{os.getpid()}")
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, os.path.join(root, "summary.txt"))
    return text

"""ffvo fleet batch mode: one `ffvo run` per drive of a manifest, as tasks on a Ray cluster.

Modules, one job each:
  manifest    - the drive list (JSON lines or CSV) -> validated Drive records
  drive_spec  - a drive's `ffvo run` command line and the hash that names its settings
  markers     - the per-drive done / failed markers (written atomically, last)
  resources   - what each task declares: CPUs from --threads, memory from `ffvo inspect --estimate`
  drive_task  - the task body that runs on a worker: skip, resume, run, classify the exit
  engine      - Ray: connect, submit with resources and retries, gather
  summary     - summary.json and the text table

The engine stays here: runtime/ and model/ never see it (docs/fleet.md).
"""

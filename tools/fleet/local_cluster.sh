# A real Ray cluster on loopback for tests and benchmarks, sourced by tests/cli/fleet_ray.sh and
# tools/fleet/bench_fleet.sh:
#   source tools/fleet/local_cluster.sh
#   fleet_venv VENV_DIR                      # venv with tools/requirements-fleet.txt (made if missing)
#   cluster_init TMPDIR                      # Ray temp dir and logs; a fresh auth token
#   trap cluster_teardown EXIT
#   cluster_start_head CPUS                  # sets CLUSTER_ADDRESS=127.0.0.1:PORT
#   cluster_start_worker NAME CPUS MEM_BYTES
#   cluster_start_workers COUNT CPUS MEM_BYTES   # w1..wCOUNT, in parallel
# Each node runs `ray start --block` in its own session, so its whole process tree is one process
# group that teardown stops (TERM, then KILL); processes that left the group (Ray workers, the
# ffvo they run) are found by the temp dir in their command line. Nothing else is touched.
_cluster_src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)

fleet_venv() {
  FLEET_VENV=$1
  if ! "$FLEET_VENV/bin/python" -c "import ray" 2>/dev/null; then
    echo "local_cluster: installing Ray into $FLEET_VENV" >&2
    if ! /usr/bin/python3 -m venv "$FLEET_VENV"; then
      echo "local_cluster: cannot create a venv with /usr/bin/python3: install Debian's python3-venv" >&2
      return 1
    fi
    "$FLEET_VENV/bin/pip" install -q -r "$_cluster_src/tools/requirements-fleet.txt" || return 1
  fi
  FLEET_PY="$FLEET_VENV/bin/python"
  FLEET_RAY="$FLEET_VENV/bin/ray"
  export RAY_USAGE_STATS_ENABLED=0
}

cluster_init() {
  CLUSTER_TMP=$1
  CLUSTER_PGIDS=()
  mkdir -p "$CLUSTER_TMP"
  # Ray's token authentication, with a token of this cluster only (nodes and the driver inherit
  # the environment), so nothing is read from or written to ~/.ray.
  export RAY_AUTH_MODE=token
  RAY_AUTH_TOKEN=$("$FLEET_PY" -c 'import secrets; print(secrets.token_hex(32))')
  export RAY_AUTH_TOKEN
}

cluster_teardown() {
  set +e
  local g p alive
  for g in "${CLUSTER_PGIDS[@]}"; do kill -TERM -- "-$g" 2>/dev/null; done
  for _ in $(seq 1 50); do
    alive=0
    for g in "${CLUSTER_PGIDS[@]}"; do kill -0 -- "-$g" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && break
    sleep 0.2
  done
  for g in "${CLUSTER_PGIDS[@]}"; do kill -KILL -- "-$g" 2>/dev/null; done
  for p in /proc/[0-9]*; do
    if { tr '\0' ' ' < "$p/cmdline"; } 2>/dev/null | grep -qF "$CLUSTER_TMP/"; then
      kill -KILL "${p#/proc/}" 2>/dev/null
    fi
  done
  CLUSTER_PGIDS=()
}

_cluster_node() {  # name ray-start-args...
  local name=$1 try pid
  shift
  for try in 1 2 3; do
    setsid "$FLEET_RAY" start --block --node-ip-address=127.0.0.1 --disable-usage-stats \
      --include-log-monitor=false "$@" > "$CLUSTER_TMP/$name.log" 2>&1 &
    pid=$!
    for _ in $(seq 1 240); do
      if grep -q "Ray runtime started" "$CLUSTER_TMP/$name.log"; then
        CLUSTER_PGIDS+=("$pid")
        return 0
      fi
      kill -0 $pid 2>/dev/null || break
      sleep 0.25
    done
    # Ray gives a raylet 30 s to register with the GCS; a loaded machine can miss that.
    kill -KILL -- "-$pid" 2>/dev/null
    wait $pid 2>/dev/null
    sleep 1
    echo "local_cluster: $name did not start (try $try): $(tail -1 "$CLUSTER_TMP/$name.log")" >&2
  done
  echo "local_cluster: could not start Ray node $name: $(tail -5 "$CLUSTER_TMP/$name.log")" >&2
  return 1
}

cluster_start_head() {  # cpus
  local port
  port=$("$FLEET_PY" -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
  # Ray's Unix sockets live under --temp-dir (107-byte path limit): keep CLUSTER_TMP short.
  _cluster_node head --head --port="$port" --num-cpus="$1" --include-dashboard=false \
    --temp-dir="$CLUSTER_TMP/ray" || return 1
  CLUSTER_ADDRESS="127.0.0.1:$port"
}

cluster_start_worker() {  # name cpus memory-bytes
  _cluster_node "$1" --address="$CLUSTER_ADDRESS" --num-cpus="$2" --memory="$3"
}

# Workers join in parallel (start-up is mostly waiting on the head); the caller's shell keeps
# their process groups through the status files.
cluster_start_workers() {  # count cpus memory-bytes  -> nodes w1..wN
  local i rc=0 pids=()
  for i in $(seq 1 "$1"); do
    ( cluster_start_worker "w$i" "$2" "$3" && echo "${CLUSTER_PGIDS[-1]}" > "$CLUSTER_TMP/w$i.pgid" ) &
    pids+=($!)
  done
  for i in "${!pids[@]}"; do wait "${pids[$i]}" || rc=1; done
  for i in $(seq 1 "$1"); do
    [ -s "$CLUSTER_TMP/w$i.pgid" ] && CLUSTER_PGIDS+=("$(cat "$CLUSTER_TMP/w$i.pgid")")
  done
  return $rc
}

#!/bin/bash
# ffvo render --video (issue 19 §2): a 10-frame 320x180 chase fly-through of a synthetic street
# reads back through OpenCV with 10 frames of that size; the orbit view and the MJPG (.avi) path
# work too; an interrupted video leaves nothing; a path that cannot be written fails with a message naming it, before any frame is
# rendered, and leaves nothing behind.
set -eu
FFVO="$1"
PY=/usr/bin/python3
"$PY" -c "import cv2" 2> /dev/null \
  || { echo "FAIL: $PY has no cv2 (Debian python3-opencv; tools/install_deps.sh)" >&2; exit 1; }
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
# 20 KITTI poses driving along +z (camera forward) a metre apart, camera axes = world axes.
for i in $(seq 0 19); do echo "1 0 0 0 0 1 0 0 0 0 1 $i"; done > "$TMP/traj.txt"
frames() {
  "$PY" - "$1" <<'PYEOF'
import sys, cv2
c = cv2.VideoCapture(sys.argv[1])
n, shape = 0, None
while True:
    ok, f = c.read()
    if not ok:
        break
    n, shape = n + 1, f.shape
print(n, shape[1] if shape else 0, shape[0] if shape else 0)
PYEOF
}
"$FFVO" render --traj "$TMP/traj.txt" --synth-points 20000 --video "$TMP/chase.mp4" --size 320x180 --stride 2 \
  --fps 10 > "$TMP/log" 2>&1 || { cat "$TMP/log"; exit 1; }
cat "$TMP/log"
grep -q "video: $TMP/chase.mp4, .*(avc1\|mp4v)" "$TMP/log" || { echo "FAIL: the log does not name the codec"; exit 1; }
got=$(frames "$TMP/chase.mp4")
[ "$got" = "10 320 180" ] || { echo "FAIL: chase.mp4 reads back as '$got', not 10 frames of 320x180"; exit 1; }
"$FFVO" render --traj "$TMP/traj.txt" --synth-points 20000 --video "$TMP/orbit.avi" --view orbit --size 320x180 \
  --stride 4 2>&1 | grep -q "Motion JPEG (MJPG)"
got=$(frames "$TMP/orbit.avi")
[ "$got" = "5 320 180" ] || { echo "FAIL: orbit.avi reads back as '$got', not 5 frames of 320x180"; exit 1; }
# Bad paths: a missing folder, a folder that is a file, an unknown container.
touch "$TMP/file"
for bad in "$TMP/missing/v.mp4" "$TMP/file/v.mp4" "$TMP/v.gif"; do
  if "$FFVO" render --traj "$TMP/traj.txt" --synth-points 2000 --video "$bad" --size 320x180 2> "$TMP/err"; then
    echo "FAIL: --video $bad succeeded"; exit 1
  fi
  grep -q "$bad" "$TMP/err" || { echo "FAIL: the error does not name $bad:"; cat "$TMP/err"; exit 1; }
  test ! -e "$bad"
done
if "$FFVO" render --traj "$TMP/traj.txt" --synth-points 2000 --video "$TMP/odd.mp4" --size 321x180 2> "$TMP/err"; then
  echo "FAIL: an odd frame size was accepted"; exit 1
fi
# Interrupted (SIGINT) part way: exit 130 and neither the video nor its temporary file is left.
for i in $(seq 0 299); do echo "1 0 0 0 0 1 0 0 0 0 1 $i"; done > "$TMP/long.txt"
"$FFVO" render --traj "$TMP/long.txt" --synth-points 20000 --video "$TMP/stopped.mp4" --size 640x360 2> "$TMP/err" &
pid=$!
sleep 3
kill -INT $pid
rc=0
wait $pid || rc=$?
[ $rc -eq 130 ] || { echo "FAIL: an interrupted video exits $rc, not 130"; cat "$TMP/err"; exit 1; }
test ! -e "$TMP/stopped.mp4"
ls "$TMP" | grep -q partial && { echo "FAIL: a temporary video was left behind"; ls "$TMP"; exit 1; }
test ! -e "$TMP/odd.mp4"
echo ok

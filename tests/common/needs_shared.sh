# Sourced by the tests/cli scripts that read the sibling ../shared folder:
#   needs_shared DIR REL...   exits 77 (ctest: skipped) with one line naming what is missing
# when a clone has no such folder, instead of failing (issue 16 §3). CI has it and runs them all.
needs_shared() {
  local dir=$1
  shift
  local rel
  for rel in "$@"; do
    if [ ! -e "$dir/$rel" ]; then
      echo "SKIPPED: needs $dir/$rel (the sibling shared/ folder, README \"Test data\"): not found"
      exit 77
    fi
  done
}

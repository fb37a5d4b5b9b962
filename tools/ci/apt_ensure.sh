# Sourced by the set-up and CI scripts: apt_ensure LABEL PKG... installs the Debian packages
# that are not installed yet (one apt-get update + install, as root or via sudo) and does nothing
# when all are there. APT_ENSURE_ARCH=arm64 first adds that foreign architecture (cross builds).
apt_ensure() {
  local label=$1 p
  shift
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "$label: all $# packages present"
    return 0
  fi
  local sudo=""
  [ "$(id -u)" = 0 ] || sudo=sudo
  echo "$label: installing ${missing[*]}"
  if [ -n "${APT_ENSURE_ARCH:-}" ]; then
    dpkg --print-foreign-architectures | grep -qx "$APT_ENSURE_ARCH" || $sudo dpkg --add-architecture "$APT_ENSURE_ARCH"
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
}

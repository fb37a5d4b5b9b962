#!/usr/bin/env bash
# Guards issue 15 §0: a per-ISA object file (compiled with its ISA's flags, e.g. *_avx512.cpp.o)
# must define no weak or unique symbol. Such a symbol is an inline function or template that
# other, generic files may also use; the linker keeps one copy for the whole program, and if it
# keeps the per-ISA one, generic code runs AVX-512 (or AMX, dotprod, ...) instructions on CPUs
# without them (an AVX-512 std::vector::_M_fill_assign took SIGILL on an AVX2-only EPYC).
# runtime/kernels/isa_local.h says what per-ISA files use instead.
# Usage: check_isa_symbols.sh LIB.a...   (ctest passes every project library with kernels)
# Exit: 0 clean, 1 a leak (each symbol listed with its object), 2 a usage or tool error.
set -euo pipefail
nm_bin="${NM:-nm}"
command -v "$nm_bin" > /dev/null || { echo "check_isa_symbols: '$nm_bin' not found" >&2; exit 2; }
[ $# -gt 0 ] || { echo "usage: check_isa_symbols.sh LIB.a..." >&2; exit 2; }
isa_member='_(avx2|avx512|vnni|bf16|neon|neon_dot|neon_fp16)\.(cpp|cc|c)\.o$'
listing=$(mktemp)
trap 'rm -f "$listing"' EXIT
objects=0
for lib in "$@"; do
  [ -f "$lib" ] || { echo "check_isa_symbols: $lib: no such file" >&2; exit 2; }
  # -A: "LIB:MEMBER:ADDRESS TYPE NAME" for every defined symbol of every member.
  "$nm_bin" -A --defined-only "$lib" > "$listing" 2> /dev/null ||
    { echo "check_isa_symbols: $lib: $nm_bin cannot read it" >&2; exit 2; }
  n=$(ar t "$lib" | grep -cE "$isa_member" || true)
  objects=$((objects + n))
  # W/V: weak function / object; u: GNU unique (a static local of inline code). The one weak
  # datum every C++ object with unwind tables has, DW.ref.__gxx_personality_v0 (a pointer to
  # the libstdc++ personality routine, not code), is allowed.
  awk -v pat="$isa_member" '{
      split($1, f, ":"); member = f[2]
      if (member ~ pat && $2 ~ /^[WVu]$/ && $3 != "DW.ref.__gxx_personality_v0")
        print member " " $2 " " $3
    }' "$listing" >> "$listing.leaks"
done
if [ "$objects" -eq 0 ]; then
  echo "check_isa_symbols: no per-ISA object in $* (a renamed kernel file?)" >&2
  rm -f "$listing.leaks"
  exit 2
fi
if [ -s "$listing.leaks" ]; then
  while read -r member type sym; do
    echo "check_isa_symbols: $member defines weak symbol ($type) $(echo "$sym" | c++filt)"
  done < "$listing.leaks"
  echo "check_isa_symbols: $(wc -l < "$listing.leaks") weak symbol(s) in per-ISA objects: FAILED"
  rm -f "$listing.leaks"
  exit 1
fi
rm -f "$listing.leaks"
echo "check_isa_symbols: $objects per-ISA objects in $# librar(ies), no weak symbols: passed"

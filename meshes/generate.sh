#!/usr/bin/env bash
# Regenerate the FE meshes (MSH 2.2, all quadrilaterals) from their gmsh geometries
# and check them with check_msh.py.
#
# usage: meshes/generate.sh [NAME [h [OUT.msh]]]
#   no argument      every NAME.geo -> NAME.msh at its default size (the committed meshes)
#   NAME             one geometry: griffiths_lane_ex1 | ssnp006_slope | dike | dike_rock_toe (or all)
#   h                mesh size override (gmsh -setnumber h); the mesh is then written to
#                    NAME_h<h>.msh (not over the committed one) unless OUT.msh is given
# Needs Debian's gmsh (4.8.4 tested): apt-get install gmsh
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
names=(griffiths_lane_ex1 ssnp006_slope dike dike_rock_toe)

usage() { echo "usage: $0 [NAME [h [OUT.msh]]]   NAME: ${names[*]} | all" >&2; exit 2; }

# expected physical tags: surfaces / curves
tags() {
  case "$1" in
    griffiths_lane_ex1|ssnp006_slope) echo "1 1,2,4" ;;
    dike) echo "1,2 1,2,3,4" ;;
    dike_rock_toe) echo "1,2,3 1,2,3,4" ;;
  esac
}

if ! command -v gmsh >/dev/null 2>&1; then
  echo "$0: gmsh not found; install it (Debian: apt-get install gmsh)" >&2
  exit 1
fi

[[ $# -le 3 ]] || usage
name="${1:-all}"
h="${2:-}"
out="${3:-}"
if [[ "$name" == "-h" || "$name" == "--help" ]]; then usage; fi
if [[ "$name" == "all" ]]; then
  [[ -z "$out" ]] || { echo "$0: OUT.msh needs a single NAME" >&2; exit 2; }
  list=("${names[@]}")
else
  [[ -f "$here/$name.geo" ]] || { echo "$0: no geometry $here/$name.geo (NAME: ${names[*]})" >&2; exit 2; }
  list=("$name")
fi
if [[ -n "$h" ]] && ! [[ "$h" =~ ^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$ ]]; then
  echo "$0: h must be a positive number, got '$h'" >&2; exit 2
fi

for n in "${list[@]}"; do
  args=()
  if [[ -n "$h" ]]; then
    args=(-setnumber h "$h")
    msh="${out:-$here/${n}_h$h.msh}"
  else
    msh="${out:-$here/$n.msh}"
  fi
  log="$(mktemp)"
  if ! gmsh -2 "$here/$n.geo" "${args[@]}" -format msh22 -o "$msh" >"$log" 2>&1; then
    cat "$log" >&2; rm -f "$log"
    echo "$0: gmsh failed on $n.geo" >&2; exit 1
  fi
  rm -f "$log"
  if command -v python3 >/dev/null 2>&1; then
    read -r s c <<<"$(tags "$n")"
    if [[ -n "${s:-}" ]]; then
      python3 "$here/check_msh.py" "$msh" --surfaces "$s" --curves "$c"
    fi
  else
    echo "$msh (python3 not found: not checked)"
  fi
done

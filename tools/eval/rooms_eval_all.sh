#!/usr/bin/env bash
# Room segmentation by the navigation-graph method (seekmap-eval rooms) on
# all 40 IPA maps (20 floor plans without and 20 with furniture), scored
# against the IPA ground truth (seekmap-eval rooms-score --format ipa).
# Prints a per-map table (precision/recall mean %, rooms, doors, wall time)
# and the per-set means.
#
# usage: tools/eval/rooms_eval_all.sh [--bin DIR] [--data DIR] [--out DIR]
#                                     [--maps "name ..."] [-- ROOMS_ARGS...]
#   --bin   directory with seekmap-eval (default build/bin)
#   --data  the rooms data (default $SEEKMAP_DATA/rooms or ../shared/data/rooms)
#   --out   where label images go (default a temporary directory)
#   --maps  subset of map names (default all 20)
#   ROOMS_ARGS are passed to `seekmap-eval rooms` (e.g. --no-map-cues).
# Example: tools/eval/rooms_eval_all.sh --bin build-nav/bin
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
bin="$here/build/bin"
data="${SEEKMAP_DATA:-$here/../shared/data}/rooms"
out=""
maps=""
extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --maps) maps="$2"; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "rooms_eval_all.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
eval_bin="$bin/seekmap-eval"
[[ -x "$eval_bin" ]] || { echo "rooms_eval_all.sh: no $eval_bin (build seekmap-eval)" >&2; exit 2; }
dir="$data/ipa/maps"
[[ -d "$dir" ]] || { echo "rooms_eval_all.sh: no IPA maps at $dir" >&2; exit 2; }
if [[ -z "$out" ]]; then out="$(mktemp -d)"; fi
mkdir -p "$out"
if [[ -z "$maps" ]]; then
  maps="$(cd "$dir" && ls *_gt_segmentation.png | sed 's/_gt_segmentation.png//' | sort | tr '\n' ' ')"
fi
start=$(date +%s.%N)
printf '%-30s %9s %9s %6s %6s %8s\n' map precision recall rooms doors wall_s
for set in plain furnitures; do
  for m in $maps; do
    if [[ $set == plain ]]; then img="$dir/$m.png"; name="$m"; else img="$dir/${m}_furnitures.png"; name="${m}_furnitures"; fi
    report="$("$eval_bin" rooms --map "$img" --out "$out/$name.labels.png" "${extra[@]}")"
    score="$("$eval_bin" rooms-score --gt "$dir/${m}_gt_segmentation.png" --labels "$out/$name.labels.png" --format ipa)"
    p=$(awk '/^precision mean:/ {print $3}' <<<"$score")
    r=$(awk '/^recall mean:/ {print $3}' <<<"$score")
    rooms=$(awk '/^rooms:/ {print $2}' <<<"$report")
    doors=$(awk '/^doors:/ {print $2}' <<<"$report")
    wall=$(awk '/^time:/ {print $2}' <<<"$report")
    printf '%-30s %9s %9s %6s %6s %8s\n' "$name" "$p" "$r" "$rooms" "$doors" "$wall"
    echo "$set $p $r $wall" >>"$out/summary.txt.$$"
  done
done
end=$(date +%s.%N)
awk '{n[$1]++; p[$1]+=$2; r[$1]+=$3; t[$1]+=$4}
     END {for (s in n) printf "MEAN %-10s maps %2d  precision %.2f %%  recall %.2f %%  wall %.1f s\n", s, n[s], p[s]/n[s], r[s]/n[s], t[s]}' \
  "$out/summary.txt.$$" | sort
rm -f "$out/summary.txt.$$"
printf 'total wall time %.1f s; labels in %s\n' "$(echo "$end - $start" | bc)" "$out"

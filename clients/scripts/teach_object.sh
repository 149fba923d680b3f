#!/usr/bin/env bash
# teach_object.sh: teach a new object from a camera view (two pictures, or a picture and a mask).
# RPC: seekmap.v1.ObjectService/TeachObject, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: none (REST or this script)
# REST: POST /v1/objects:teach  body {"name": "cup", "objectImage": "<base64>", "backgroundImage": "<base64>"}
#   NAME WITH.png --background WITHOUT.png   segment by differencing the two views
#   NAME WITH.png --mask MASK.png            use the given mask (non-zero = object)
#   add --dry-run to see the mask (response object.maskPng, base64 PNG) without storing anything
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "NAME IMAGE (--background IMAGE | --mask MASK) [--dry-run]" \
  "Calls seekmap.v1.ObjectService/TeachObject on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -ge 4 && $# -le 5 ]] || usage
name=$1 image=$2 kind=$3 other=$4 dry=false
[[ $kind == --background || $kind == --mask ]] || usage
if [[ $# -eq 5 ]]; then [[ $5 == --dry-run ]] || usage; dry=true; fi
[[ -f $image && -f $other ]] || { echo "teach_object.sh: $image or $other is not a file" >&2; exit 2; }
field=backgroundImage
[[ $kind == --mask ]] && field=maskPng

body=$(printf '{"name": %s, "objectImage": "%s", "%s": "%s", "dryRun": %s}' \
  "$(json_string "$name")" "$(base64 -w0 "$image")" "$field" "$(base64 -w0 "$other")" "$dry")
seekmap_call "$body" seekmap.v1.ObjectService/TeachObject "none"

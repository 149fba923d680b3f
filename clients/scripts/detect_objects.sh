#!/usr/bin/env bash
# detect_objects.sh: find taught objects in a camera image (RFCH hypotheses, SIFT verification).
# RPC: seekmap.v1.ObjectService/DetectObjects, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: none (REST or this script)
# REST: POST /v1/objects:detect  body {"image": "<base64>", "names": ["cup"], "verify": true}
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "IMAGE [NAME...]" \
  "Calls seekmap.v1.ObjectService/DetectObjects on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -ge 1 ]] || usage
image=$1
shift
[[ -f $image ]] || { echo "detect_objects.sh: $image is not a file" >&2; exit 2; }
names=""
for n in "$@"; do names+="${names:+, }$(json_string "$n")"; done

body=$(printf '{"image": "%s", "names": [%s], "verify": true}' "$(base64 -w0 "$image")" "$names")
seekmap_call "$body" seekmap.v1.ObjectService/DetectObjects "none"

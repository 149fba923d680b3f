#!/usr/bin/env bash
# add_place.sh: add a named place (charger, sofa) at a pose or where the robot is.
# RPC: seekmap.v1.RoomService/AddPlace, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: none
# REST: POST /v1/places  body {"name": "charger", "pose": {"xM": 1, "yM": 2, "thetaRad": 0}}
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "NAME [X_M Y_M THETA_RAD]" \
  "Calls seekmap.v1.RoomService/AddPlace on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"

[[ $# -eq 1 || $# -eq 4 ]] || usage
name=$1
if [[ $# -eq 4 ]]; then
  num='^-?[0-9]+([.][0-9]+)?$'
  [[ $2 =~ $num && $3 =~ $num && $4 =~ $num ]] || usage
  body=$(printf '{"name": %s, "pose": {"xM": %s, "yM": %s, "thetaRad": %s}}' \
    "$(json_string "$name")" "$2" "$3" "$4")
else
  body=$(printf '{"name": %s}' "$(json_string "$name")")
fi
seekmap_call "$body" seekmap.v1.RoomService/AddPlace "none"

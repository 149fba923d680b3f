#!/usr/bin/env bash
# load_map.sh: replace the mapping state with a stored map and make it active.
# A map saved with its SLAM map is then localised in: give X Y THETA (metres,
# radians, map frame) if the robot's pose is known, else the daemon searches
# the whole map (GetStatus shows localized).
# RPC: seekmap.v1.MapService/LoadMap, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap load-map NAME
# REST: POST /v1/maps/NAME:load
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "NAME [X Y THETA]" \
  "Calls seekmap.v1.MapService/LoadMap on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -eq 1 || $# -eq 4 ]] || usage

if [[ $# -eq 4 ]]; then
  num='^-?[0-9]+([.][0-9]+)?$'
  [[ $2 =~ $num && $3 =~ $num && $4 =~ $num ]] || usage
  body=$(printf '{"name": %s, "initialPose": {"xM": %s, "yM": %s, "thetaRad": %s}}' \
    "$(json_string "$1")" "$2" "$3" "$4")
else
  body=$(printf '{"name": %s}' "$(json_string "$1")")
fi
seekmap_call "$body" seekmap.v1.MapService/LoadMap "seekmap load-map NAME"

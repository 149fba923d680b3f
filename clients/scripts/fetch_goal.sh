#!/usr/bin/env bash
# fetch_goal.sh: how to get an object: the path and approach pose, or the search plan when it is not known there.
# RPC: seekmap.v1.SearchService/FetchGoal, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap fetch [--room ROOM_ID] NAME...
# REST: GET /v1/objects:fetchGoal/NAME?room_id=ROOM_ID&standoff_m=0.6
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[--room ROOM_ID] NAME..." \
  "Calls seekmap.v1.SearchService/FetchGoal on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
room=0
if [[ ${1:-} == --room ]]; then
  [[ $# -ge 2 && $2 =~ ^[0-9]+$ ]] || usage
  room=$2
  shift 2
fi
[[ $# -ge 1 ]] || usage
body=$(printf '{"name": %s, "roomId": "%s"}' "$(json_string "$*")" "$room")
seekmap_call "$body" seekmap.v1.SearchService/FetchGoal "seekmap fetch [--room ROOM_ID] NAME..."

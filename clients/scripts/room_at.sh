#!/usr/bin/env bash
# room_at.sh: the room containing a map point.
# RPC: seekmap.v1.RoomService/RoomAt, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: none
# REST: GET /v1/rooms:at?x=X_M&y=Y_M
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "X_M Y_M" \
  "Calls seekmap.v1.RoomService/RoomAt on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"

[[ $# -eq 2 ]] || usage
num='^-?[0-9]+([.][0-9]+)?$'
[[ $1 =~ $num && $2 =~ $num ]] || usage

body=$(printf '{"xM": %s, "yM": %s}' "$1" "$2")
seekmap_call "$body" seekmap.v1.RoomService/RoomAt "none"

#!/usr/bin/env bash
# clear_label.sh: remove a room's label.
# RPC: seekmap.v1.RoomService/ClearLabel, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap unlabel ROOM_ID
# REST: POST /v1/rooms/ROOM_ID:clearLabel
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "ROOM_ID" \
  "Calls seekmap.v1.RoomService/ClearLabel on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -eq 1 ]] || usage
[[ $1 =~ ^[0-9]+$ ]] || usage

body=$(printf '{"roomId": "%s"}' "$1")
seekmap_call "$body" seekmap.v1.RoomService/ClearLabel "seekmap unlabel ROOM_ID"

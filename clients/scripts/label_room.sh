#!/usr/bin/env bash
# label_room.sh: give a room a name (several words are joined by spaces).
# RPC: seekmap.v1.RoomService/LabelRoom, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap label ROOM_ID NAME...
# REST: POST /v1/rooms/ROOM_ID:label with {"name": "NAME"}
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "ROOM_ID NAME..." \
  "Calls seekmap.v1.RoomService/LabelRoom on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -ge 2 ]] || usage
[[ $1 =~ ^[0-9]+$ ]] || usage

room_id=$1
shift
name="$*"

body=$(printf '{"roomId": "%s", "name": %s}' "$room_id" "$(json_string "$name")")
seekmap_call "$body" seekmap.v1.RoomService/LabelRoom "seekmap label ROOM_ID NAME..."

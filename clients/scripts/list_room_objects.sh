#!/usr/bin/env bash
# list_room_objects.sh: the objects placed in a room of the active map.
# RPC: seekmap.v1.SearchService/ListRoomObjects, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap room-objects ROOM_ID
# REST: GET /v1/rooms/ROOM_ID/objects
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "ROOM_ID" \
  "Calls seekmap.v1.SearchService/ListRoomObjects on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"

[[ $# -eq 1 && $1 =~ ^[0-9]+$ ]] || usage
body=$(printf '{"roomId": "%s"}' "$1")
seekmap_call "$body" seekmap.v1.SearchService/ListRoomObjects "seekmap room-objects ROOM_ID"

#!/usr/bin/env bash
# delete_map.sh: delete a stored map and its room labels (not the active map).
# RPC: seekmap.v1.MapService/DeleteMap, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap delete-map NAME
# REST: DELETE /v1/maps/NAME
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "NAME" \
  "Calls seekmap.v1.MapService/DeleteMap on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -eq 1 ]] || usage

body=$(printf '{"name": %s}' "$(json_string "$1")")
seekmap_call "$body" seekmap.v1.MapService/DeleteMap "seekmap delete-map NAME"

#!/usr/bin/env bash
# load_map.sh: replace the mapping state with a stored map and make it active.
# RPC: seekmap.v1.MapService/LoadMap, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap load-map NAME
# REST: POST /v1/maps/NAME:load
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "NAME" \
  "Calls seekmap.v1.MapService/LoadMap on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -eq 1 ]] || usage

body=$(printf '{"name": %s}' "$(json_string "$1")")
seekmap_call "$body" seekmap.v1.MapService/LoadMap "seekmap load-map NAME"

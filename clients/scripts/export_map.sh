#!/usr/bin/env bash
# export_map.sh: the map in ROS map_server form (YAML + PGM, base64 in the JSON reply).
# RPC: seekmap.v1.MapService/ExportMap, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: none
# REST: GET /v1/map:export
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[NAME]" \
  "Calls seekmap.v1.MapService/ExportMap on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"

[[ $# -le 1 ]] || usage

body=$(printf '{"name": %s}' "$(json_string "${1:-}")")
seekmap_call "$body" seekmap.v1.MapService/ExportMap "none"

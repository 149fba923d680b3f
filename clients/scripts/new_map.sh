#!/usr/bin/env bash
# new_map.sh: start a new, empty map NAME and make it active (mapping starts
# afresh; the previous map keeps what was last saved into it).
# RPC: seekmap.v1.MapService/NewMap, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# REST: POST /v1/maps:new  body {"name": "..."}
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "NAME" \
  "Calls seekmap.v1.MapService/NewMap on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -eq 1 ]] || usage

body=$(printf '{"name": %s}' "$(json_string "$1")")
seekmap_call "$body" seekmap.v1.MapService/NewMap "none"

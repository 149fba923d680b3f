#!/usr/bin/env bash
# save_map.sh: snapshot the mapping state; no NAME: into the active map.
# RPC: seekmap.v1.MapService/SaveMap, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap save-map [NAME] [--overwrite]
# REST: POST /v1/maps:save with {"name": "NAME", "overwrite": false}
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[NAME] [--overwrite]" \
  "Calls seekmap.v1.MapService/SaveMap on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"

name=""
overwrite=false
for arg in "$@"; do
  case $arg in
    --overwrite) overwrite=true ;;
    -*) usage ;;
    *)
      [[ -z $name ]] || usage
      name=$arg
      ;;
  esac
done

body=$(printf '{"name": %s, "overwrite": %s}' "$(json_string "$name")" "$overwrite")
seekmap_call "$body" seekmap.v1.MapService/SaveMap "seekmap save-map [NAME] [--overwrite]"

#!/usr/bin/env bash
# where_is.sh: where an object is: room, position with uncertainty, last seen, and a sentence (--sightings lists them).
# RPC: seekmap.v1.SearchService/WhereIs, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap where NAME...
# REST: GET /v1/objects:whereIs/NAME?sightings=true
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[--sightings] NAME..." \
  "Calls seekmap.v1.SearchService/WhereIs on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"

sightings=false
if [[ ${1:-} == --sightings ]]; then
  sightings=true
  shift
fi
[[ $# -ge 1 ]] || usage
body=$(printf '{"name": %s, "includeSightings": %s}' "$(json_string "$*")" "$sightings")
seekmap_call "$body" seekmap.v1.SearchService/WhereIs "seekmap where NAME..."

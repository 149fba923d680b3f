#!/usr/bin/env bash
# get_map.sh: the occupancy grid as an image (base64 in the JSON reply).
# RPC: seekmap.v1.MapService/GetMap, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: none
# REST: GET /v1/map.png (the image) or GET /v1/map?format=pgm (JSON)
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[png|pgm]" \
  "Calls seekmap.v1.MapService/GetMap on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"

[[ $# -le 1 ]] || usage
case "${1:-png}" in
  png) format=MAP_IMAGE_FORMAT_PNG ;;
  pgm) format=MAP_IMAGE_FORMAT_PGM ;;
  *) usage ;;
esac

body=$(printf '{"format": "%s"}' "$format")
seekmap_call "$body" seekmap.v1.MapService/GetMap "none"

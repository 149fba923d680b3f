#!/usr/bin/env bash
# get_object.sh: one object model by id (a number) or by name; images come base64-encoded.
# RPC: seekmap.v1.ObjectService/GetObject, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap object ID_OR_NAME
# REST: GET /v1/objects/ID or GET /v1/objects:byName/NAME
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "ID_OR_NAME" \
  "Calls seekmap.v1.ObjectService/GetObject on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -eq 1 ]] || usage

if [[ $1 =~ ^[0-9]+$ ]]; then
  body=$(printf '{"objectId": "%s"}' "$1")
else
  body=$(printf '{"name": %s}' "$(json_string "$1")")
fi
seekmap_call "$body" seekmap.v1.ObjectService/GetObject "seekmap object ID_OR_NAME"

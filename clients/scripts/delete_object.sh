#!/usr/bin/env bash
# delete_object.sh: delete an object model.
# RPC: seekmap.v1.ObjectService/DeleteObject, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap delete-object ID
# REST: DELETE /v1/objects/ID
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "ID" \
  "Calls seekmap.v1.ObjectService/DeleteObject on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -eq 1 ]] || usage
[[ $1 =~ ^[0-9]+$ ]] || usage

body=$(printf '{"objectId": "%s"}' "$1")
seekmap_call "$body" seekmap.v1.ObjectService/DeleteObject "seekmap delete-object ID"

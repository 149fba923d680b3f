#!/usr/bin/env bash
# rename_object.sh: rename an object model (several words are joined by spaces).
# RPC: seekmap.v1.ObjectService/RenameObject, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap rename ID NEW_NAME...
# REST: POST /v1/objects/ID:rename with {"newName": "NEW_NAME"}
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "ID NEW_NAME..." \
  "Calls seekmap.v1.ObjectService/RenameObject on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -ge 2 ]] || usage
[[ $1 =~ ^[0-9]+$ ]] || usage

object_id=$1
shift
new_name="$*"

body=$(printf '{"objectId": "%s", "newName": %s}' "$object_id" "$(json_string "$new_name")")
seekmap_call "$body" seekmap.v1.ObjectService/RenameObject "seekmap rename ID NEW_NAME..."

#!/usr/bin/env bash
# list_objects.sh: the stored object models.
# RPC: seekmap.v1.ObjectService/ListObjects, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap objects
# REST: GET /v1/objects
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "" \
  "Calls seekmap.v1.ObjectService/ListObjects on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -eq 0 ]] || usage

# An empty request: no -d body.
seekmap_call "" seekmap.v1.ObjectService/ListObjects "seekmap objects"

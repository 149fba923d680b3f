#!/usr/bin/env bash
# watch_health.sh: stream health changes of the server, or of SERVICE, until Ctrl-C.
# RPC: grpc.health.v1.Health/Watch, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap status (the healthy line, once)
# REST: none
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[SERVICE]" \
  "Calls grpc.health.v1.Health/Watch on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -le 1 ]] || usage

# No SERVICE: "" (the whole server).
body=$(printf '{"service": %s}' "$(json_string "${1:-}")")
seekmap_call "$body" grpc.health.v1.Health/Watch "seekmap status (the healthy line, once)"

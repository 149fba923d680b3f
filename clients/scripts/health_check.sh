#!/usr/bin/env bash
# health_check.sh: standard gRPC health check of the whole server, or of SERVICE.
# RPC: grpc.health.v1.Health/Check, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap status (the healthy line)
# REST: GET /v1/health
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[SERVICE]" \
  "Calls grpc.health.v1.Health/Check on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -le 1 ]] || usage

# No SERVICE: "" (the whole server).
body=$(printf '{"service": %s}' "$(json_string "${1:-}")")
seekmap_call "$body" grpc.health.v1.Health/Check "seekmap status (the healthy line)"

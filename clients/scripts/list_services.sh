#!/usr/bin/env bash
# list_services.sh: the services the server offers (gRPC server reflection),
# then the description of each SERVICE (default: seekmap.v1.RoomService).
# RPC: grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo, via grpcurl
# ("grpcurl list" and "grpcurl describe").
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap --help (the commands; the CLI does not use reflection)
# REST: none
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[SERVICE...]" \
  "Lists the services of \${SEEKMAP_SERVER:-127.0.0.1:50051} and describes each SERVICE." "$@"
services=("$@")
[[ ${#services[@]} -gt 0 ]] || services=(seekmap.v1.RoomService)

# Several grpcurl calls, so not seekmap_call: check for grpcurl and resolve
# $SEEKMAP_SERVER into SEEKMAP_TARGET once, then run grpcurl per request.
seekmap_require_grpcurl "seekmap --help"
seekmap_target
grpcurl -plaintext "${SEEKMAP_TARGET[@]}" list
for service in "${services[@]}"; do
  echo
  grpcurl -plaintext "${SEEKMAP_TARGET[@]}" describe "$service"
done

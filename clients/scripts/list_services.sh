#!/usr/bin/env bash
# list_services.sh: the services the server offers (gRPC server reflection),
# then the description of each SERVICE (default: seekmap.v1.RoomService).
# RPC: grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo, via grpcurl
# ("grpcurl list" and "grpcurl describe").
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap --help (the commands; the CLI does not use reflection)
set -euo pipefail

readonly PROG=${0##*/}
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  echo "usage: $PROG [SERVICE...]"
  echo "Lists the services of \${SEEKMAP_SERVER:-127.0.0.1:50051} and describes each SERVICE."
  exit 0
fi
services=("$@")
[[ ${#services[@]} -gt 0 ]] || services=(seekmap.v1.RoomService)

if ! command -v grpcurl >/dev/null 2>&1; then
  echo "$PROG: grpcurl not found. It is packaged in Debian 13 (trixie) and later" \
    "as 'grpcurl' (apt-get install grpcurl), not in Debian 12; or use the seekmap" \
    "CLI: seekmap --help" >&2
  exit 127
fi

addr=${SEEKMAP_SERVER:-127.0.0.1:50051}
if [[ $addr == unix:* ]]; then
  sock=${addr#unix:}
  target=(-unix "${sock#//}")
else
  target=("$addr")
fi

grpcurl -plaintext "${target[@]}" list
for service in "${services[@]}"; do
  echo
  grpcurl -plaintext "${target[@]}" describe "$service"
done

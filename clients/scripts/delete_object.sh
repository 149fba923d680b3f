#!/usr/bin/env bash
# delete_object.sh: delete an object model.
# RPC: seekmap.v1.ObjectService/DeleteObject, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap delete-object ID
set -euo pipefail

readonly PROG=${0##*/}
usage() {
  echo "usage: $PROG ID" >&2
  exit 2
}
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  echo "usage: $PROG ID"
  echo "Calls seekmap.v1.ObjectService/DeleteObject on \${SEEKMAP_SERVER:-127.0.0.1:50051}."
  exit 0
fi
[[ $# -eq 1 ]] || usage
[[ $1 =~ ^[0-9]+$ ]] || usage

if ! command -v grpcurl >/dev/null 2>&1; then
  echo "$PROG: grpcurl not found. It is packaged in Debian 13 (trixie) and later" \
    "as 'grpcurl' (apt-get install grpcurl), not in Debian 12; or use the seekmap" \
    "CLI: seekmap delete-object ID" >&2
  exit 127
fi

addr=${SEEKMAP_SERVER:-127.0.0.1:50051}
if [[ $addr == unix:* ]]; then
  sock=${addr#unix:}
  target=(-unix "${sock#//}")
else
  target=("$addr")
fi

body=$(printf '{"objectId": "%s"}' "$1")
exec grpcurl -plaintext -d "$body" "${target[@]}" seekmap.v1.ObjectService/DeleteObject

#!/usr/bin/env bash
# list_objects.sh: the stored object models.
# RPC: seekmap.v1.ObjectService/ListObjects, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap objects
set -euo pipefail

readonly PROG=${0##*/}
usage() {
  echo "usage: $PROG" >&2
  exit 2
}
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  echo "usage: $PROG"
  echo "Calls seekmap.v1.ObjectService/ListObjects on \${SEEKMAP_SERVER:-127.0.0.1:50051}."
  exit 0
fi
[[ $# -eq 0 ]] || usage

if ! command -v grpcurl >/dev/null 2>&1; then
  echo "$PROG: grpcurl not found. It is packaged in Debian 13 (trixie) and later" \
    "as 'grpcurl' (apt-get install grpcurl), not in Debian 12; or use the seekmap" \
    "CLI: seekmap objects" >&2
  exit 127
fi

addr=${SEEKMAP_SERVER:-127.0.0.1:50051}
if [[ $addr == unix:* ]]; then
  sock=${addr#unix:}
  target=(-unix "${sock#//}")
else
  target=("$addr")
fi

exec grpcurl -plaintext "${target[@]}" seekmap.v1.ObjectService/ListObjects

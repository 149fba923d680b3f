#!/usr/bin/env bash
# load_map.sh: replace the mapping state with a stored map and make it active.
# RPC: seekmap.v1.MapService/LoadMap, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap load-map NAME
set -euo pipefail

readonly PROG=${0##*/}
usage() {
  echo "usage: $PROG NAME" >&2
  exit 2
}
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  echo "usage: $PROG NAME"
  echo "Calls seekmap.v1.MapService/LoadMap on \${SEEKMAP_SERVER:-127.0.0.1:50051}."
  exit 0
fi
[[ $# -eq 1 ]] || usage

# Prints $1 as a JSON string literal.
json_string() {
  local s=$1
  s=${s//\\/\\\\}
  s=${s//\"/\\\"}
  s=${s//$'\n'/\\n}
  s=${s//$'\r'/\\r}
  s=${s//$'\t'/\\t}
  printf '"%s"' "$s"
}

if ! command -v grpcurl >/dev/null 2>&1; then
  echo "$PROG: grpcurl not found. It is packaged in Debian 13 (trixie) and later" \
    "as 'grpcurl' (apt-get install grpcurl), not in Debian 12; or use the seekmap" \
    "CLI: seekmap load-map NAME" >&2
  exit 127
fi

addr=${SEEKMAP_SERVER:-127.0.0.1:50051}
if [[ $addr == unix:* ]]; then
  sock=${addr#unix:}
  target=(-unix "${sock#//}")
else
  target=("$addr")
fi

body=$(printf '{"name": %s}' "$(json_string "$1")")
exec grpcurl -plaintext -d "$body" "${target[@]}" seekmap.v1.MapService/LoadMap

#!/usr/bin/env bash
# get_object.sh: one object model by id (a number) or by name; images come base64-encoded.
# RPC: seekmap.v1.ObjectService/GetObject, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap object ID_OR_NAME
set -euo pipefail

readonly PROG=${0##*/}
usage() {
  echo "usage: $PROG ID_OR_NAME" >&2
  exit 2
}
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  echo "usage: $PROG ID_OR_NAME"
  echo "Calls seekmap.v1.ObjectService/GetObject on \${SEEKMAP_SERVER:-127.0.0.1:50051}."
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

if [[ $1 =~ ^[0-9]+$ ]]; then
  body=$(printf '{"objectId": "%s"}' "$1")
else
  body=$(printf '{"name": %s}' "$(json_string "$1")")
fi

if ! command -v grpcurl >/dev/null 2>&1; then
  echo "$PROG: grpcurl not found. It is packaged in Debian 13 (trixie) and later" \
    "as 'grpcurl' (apt-get install grpcurl), not in Debian 12; or use the seekmap" \
    "CLI: seekmap object ID_OR_NAME" >&2
  exit 127
fi

addr=${SEEKMAP_SERVER:-127.0.0.1:50051}
if [[ $addr == unix:* ]]; then
  sock=${addr#unix:}
  target=(-unix "${sock#//}")
else
  target=("$addr")
fi

exec grpcurl -plaintext -d "$body" "${target[@]}" seekmap.v1.ObjectService/GetObject

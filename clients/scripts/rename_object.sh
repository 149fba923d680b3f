#!/usr/bin/env bash
# rename_object.sh: rename an object model (several words are joined by spaces).
# RPC: seekmap.v1.ObjectService/RenameObject, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap rename ID NEW_NAME...
set -euo pipefail

readonly PROG=${0##*/}
usage() {
  echo "usage: $PROG ID NEW_NAME..." >&2
  exit 2
}
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  echo "usage: $PROG ID NEW_NAME..."
  echo "Calls seekmap.v1.ObjectService/RenameObject on \${SEEKMAP_SERVER:-127.0.0.1:50051}."
  exit 0
fi
[[ $# -ge 2 ]] || usage
[[ $1 =~ ^[0-9]+$ ]] || usage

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

object_id=$1
shift
new_name="$*"

if ! command -v grpcurl >/dev/null 2>&1; then
  echo "$PROG: grpcurl not found. It is packaged in Debian 13 (trixie) and later" \
    "as 'grpcurl' (apt-get install grpcurl), not in Debian 12; or use the seekmap" \
    "CLI: seekmap rename ID NEW_NAME..." >&2
  exit 127
fi

addr=${SEEKMAP_SERVER:-127.0.0.1:50051}
if [[ $addr == unix:* ]]; then
  sock=${addr#unix:}
  target=(-unix "${sock#//}")
else
  target=("$addr")
fi

body=$(printf '{"objectId": "%s", "newName": %s}' "$object_id" "$(json_string "$new_name")")
exec grpcurl -plaintext -d "$body" "${target[@]}" seekmap.v1.ObjectService/RenameObject

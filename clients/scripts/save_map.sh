#!/usr/bin/env bash
# save_map.sh: snapshot the mapping state; no NAME: into the active map.
# RPC: seekmap.v1.MapService/SaveMap, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap save-map [NAME] [--overwrite]
set -euo pipefail

readonly PROG=${0##*/}
usage() {
  echo "usage: $PROG [NAME] [--overwrite]" >&2
  exit 2
}
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  echo "usage: $PROG [NAME] [--overwrite]"
  echo "Calls seekmap.v1.MapService/SaveMap on \${SEEKMAP_SERVER:-127.0.0.1:50051}."
  exit 0
fi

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

name=""
overwrite=false
for arg in "$@"; do
  case $arg in
    --overwrite) overwrite=true ;;
    -*) usage ;;
    *)
      [[ -z $name ]] || usage
      name=$arg
      ;;
  esac
done

if ! command -v grpcurl >/dev/null 2>&1; then
  echo "$PROG: grpcurl not found. It is packaged in Debian 13 (trixie) and later" \
    "as 'grpcurl' (apt-get install grpcurl), not in Debian 12; or use the seekmap" \
    "CLI: seekmap save-map [NAME] [--overwrite]" >&2
  exit 127
fi

addr=${SEEKMAP_SERVER:-127.0.0.1:50051}
if [[ $addr == unix:* ]]; then
  sock=${addr#unix:}
  target=(-unix "${sock#//}")
else
  target=("$addr")
fi

body=$(printf '{"name": %s, "overwrite": %s}' "$(json_string "$name")" "$overwrite")
exec grpcurl -plaintext -d "$body" "${target[@]}" seekmap.v1.MapService/SaveMap

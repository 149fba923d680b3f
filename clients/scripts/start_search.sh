#!/usr/bin/env bash
# start_search.sh: start a search for objects (names; none = all taught) in rooms (--room ID, repeatable; none = all).
# RPC: seekmap.v1.SearchService/StartSearch, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap search [--room ROOM_ID]... [NAME...]
# REST: POST /v1/searches
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[--room ROOM_ID]... [NAME...]" \
  "Calls seekmap.v1.SearchService/StartSearch on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"

names=()
rooms=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --room)
      [[ $# -ge 2 && $2 =~ ^[0-9]+$ ]] || usage
      rooms+=("\"$2\"")
      shift 2
      ;;
    -*) usage ;;
    *)
      names+=("$(json_string "$1")")
      shift
      ;;
  esac
done
join() { local IFS=,; echo "$*"; }
body=$(printf '{"objectNames": [%s], "roomIds": [%s]}' "$(join "${names[@]+"${names[@]}"}")" "$(join "${rooms[@]+"${rooms[@]}"}")")
seekmap_call "$body" seekmap.v1.SearchService/StartSearch "seekmap search [--room ROOM_ID]... [NAME...]"

#!/usr/bin/env bash
# get_search.sh: the current or last search (its state, progress and the objects found).
# RPC: seekmap.v1.SearchService/GetSearch, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap search-status
# REST: GET /v1/searches/SEARCH_ID (0 = the current or last)
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[SEARCH_ID]" \
  "Calls seekmap.v1.SearchService/GetSearch on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"

[[ $# -le 1 ]] || usage
id="${1:-0}"
[[ $id =~ ^[0-9]+$ ]] || usage
body=$(printf '{"searchId": "%s"}' "$id")
seekmap_call "$body" seekmap.v1.SearchService/GetSearch "seekmap search-status"

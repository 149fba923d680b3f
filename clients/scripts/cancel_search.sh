#!/usr/bin/env bash
# cancel_search.sh: cancel the running search (its sightings are kept).
# RPC: seekmap.v1.SearchService/CancelSearch, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap cancel-search
# REST: POST /v1/searches:cancel
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "" \
  "Calls seekmap.v1.SearchService/CancelSearch on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"

[[ $# -eq 0 ]] || usage
body="{}"
seekmap_call "$body" seekmap.v1.SearchService/CancelSearch "seekmap cancel-search"

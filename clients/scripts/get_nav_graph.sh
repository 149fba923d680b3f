#!/usr/bin/env bash
# get_nav_graph.sh: the navigation graph: nodes, edges, doors, places, room per node.
# RPC: seekmap.v1.RoomService/GetNavGraph, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap rooms (rooms only)
# REST: GET /v1/navgraph
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "" \
  "Calls seekmap.v1.RoomService/GetNavGraph on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"

[[ $# -eq 0 ]] || usage

seekmap_call "" seekmap.v1.RoomService/GetNavGraph "seekmap rooms"

#!/usr/bin/env bash
# get_trajectory.sh: the robot's SLAM-optimised trajectory in the active map.
# RPC: seekmap.v1.MapService/GetTrajectory, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: none (REST or this script)
# REST: GET /v1/trajectory?stride=STRIDE
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[STRIDE]" \
  "Calls seekmap.v1.MapService/GetTrajectory on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -le 1 ]] || usage
stride="${1:-1}"
[[ $stride =~ ^[0-9]+$ ]] || usage

body=$(printf '{"stride": %s}' "$stride")
seekmap_call "$body" seekmap.v1.MapService/GetTrajectory "none"

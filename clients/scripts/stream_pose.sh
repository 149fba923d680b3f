#!/usr/bin/env bash
# stream_pose.sh: follow the robot's pose (server stream; Ctrl-C ends it).
# RPC: seekmap.v1.RobotService/StreamPose, via grpcurl and server reflection (no .proto files).
# Server: $SEEKMAP_SERVER (host:port or unix:/path), default 127.0.0.1:50051.
# Same as: seekmap status (once)
# REST: GET /v1/pose:stream?rate_hz=RATE_HZ (newline-delimited JSON)
set -euo pipefail
# shellcheck source=_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"

seekmap_help_or_usage "[RATE_HZ]" \
  "Calls seekmap.v1.RobotService/StreamPose on \${SEEKMAP_SERVER:-127.0.0.1:50051}." "$@"
[[ $# -le 1 ]] || usage
rate="${1:-10}"
[[ $rate =~ ^[0-9]+([.][0-9]+)?$ ]] || usage

body=$(printf '{"rateHz": %s}' "$rate")
seekmap_call "$body" seekmap.v1.RobotService/StreamPose "seekmap status"

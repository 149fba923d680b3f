# shellcheck shell=bash
# _common.sh: the parts the scripts of clients/scripts/ share. Not a command: each
# script sources it, after its own `set -euo pipefail`, with
#   source "$(dirname "${BASH_SOURCE[0]}")/_common.sh"
#
#   seekmap_help_or_usage USAGE HELP "$@"   --help/-h: print the usage line and HELP, exit 0
#   usage                                   print the usage line on stderr, exit 2
#   json_string S                           print S as a JSON string literal
#   seekmap_call BODY METHOD CLI            exec grpcurl: send BODY (-d; none if "") to METHOD
#   seekmap_require_grpcurl CLI             no grpcurl: say so, suggest CLI, exit 127
#   seekmap_target                          set SEEKMAP_TARGET to grpcurl's address arguments
#
# CLI is the equivalent seekmap command, named in the message when grpcurl is missing.

readonly PROG=${0##*/}
SEEKMAP_USAGE=""

# seekmap_help_or_usage USAGE HELP ARGS...: remembers USAGE (the arguments part of
# the usage line, "" for none) for `usage`; if ARGS starts with -h or --help, prints
# "usage: PROG USAGE" and then HELP on stdout and exits 0.
seekmap_help_or_usage() {
  SEEKMAP_USAGE=$1
  local help=$2
  shift 2
  if [[ ${1:-} == -h || ${1:-} == --help ]]; then
    echo "usage: $PROG${SEEKMAP_USAGE:+ $SEEKMAP_USAGE}"
    echo "$help"
    exit 0
  fi
}

# usage: prints the usage line on stderr and exits 2 (missing or bad arguments).
usage() {
  echo "usage: $PROG${SEEKMAP_USAGE:+ $SEEKMAP_USAGE}" >&2
  exit 2
}

# json_string S: prints S as a JSON string literal.
json_string() {
  local s=$1
  s=${s//\\/\\\\}
  s=${s//\"/\\\"}
  s=${s//$'\n'/\\n}
  s=${s//$'\r'/\\r}
  s=${s//$'\t'/\\t}
  printf '"%s"' "$s"
}

# seekmap_require_grpcurl CLI: without grpcurl on PATH, says where to get it or to
# run the seekmap command CLI instead, and exits 127.
seekmap_require_grpcurl() {
  if ! command -v grpcurl >/dev/null 2>&1; then
    echo "$PROG: grpcurl not found. It is packaged in Debian 13 (trixie) and later" \
      "as 'grpcurl' (apt-get install grpcurl), not in Debian 12; or use the seekmap" \
      "CLI: $1" >&2
    exit 127
  fi
}

# seekmap_target: sets the array SEEKMAP_TARGET to grpcurl's arguments for
# $SEEKMAP_SERVER (default 127.0.0.1:50051): host:port as is; unix:/path (or
# unix:///path) as -unix /path.
seekmap_target() {
  local addr=${SEEKMAP_SERVER:-127.0.0.1:50051}
  if [[ $addr == unix:* ]]; then
    local sock=${addr#unix:}
    SEEKMAP_TARGET=(-unix "${sock#//}")
  else
    SEEKMAP_TARGET=("$addr")
  fi
}

# seekmap_call BODY METHOD CLI: replaces the script with
#   grpcurl -plaintext -d BODY TARGET METHOD
# (without -d BODY if BODY is "", i.e. an empty request), so the script's exit
# status is grpcurl's. Without grpcurl: exit 127, suggesting CLI.
seekmap_call() {
  local body=$1 method=$2 cli=$3
  seekmap_require_grpcurl "$cli"
  seekmap_target
  if [[ -n $body ]]; then
    exec grpcurl -plaintext -d "$body" "${SEEKMAP_TARGET[@]}" "$method"
  fi
  exec grpcurl -plaintext "${SEEKMAP_TARGET[@]}" "$method"
}

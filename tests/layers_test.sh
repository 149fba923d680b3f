#!/usr/bin/env bash
# The layer rule (docs/architecture.md), checked on the sources and on the
# libraries' link closures that CMake writes at configure time:
#   core/            includes nothing of drivers/, daemon/, tools/, clients/,
#                    no gRPC, HTTP, SQLite or protobuf; links none of them
#   drivers/         nothing of daemon/, tools/, clients/; no gRPC, HTTP,
#                    SQLite, no seekmap.v1 protos
#   daemon/runtime/  nothing of the layers above it (store, convert, config,
#                    service, grpc, rest, app); no gRPC, HTTP or SQLite
#                    headers; links none of them
#   daemon/convert/, daemon/service/  no gRPC or HTTP headers
#   tools/eval       links no server (seekmap_grpc_server, seekmap_rest_server,
#                    seekmap_app, httplib, libsystemd)
# usage: layers_test.sh SOURCE_DIR LINK_CLOSURE_DIR
#        layers_test.sh --self-test   (shows that a violation is caught)
set -uo pipefail

failures=0
fail() {
  echo "LAYER VIOLATION: $*"
  failures=$((failures + 1))
}

# forbid DIR REGEX WHAT: no #include in DIR's sources matches REGEX. Tests
# (*_test.cc, testing/) are not part of a layer: they may reach across (a
# store fault injected through SQLite, say).
forbid() {
  local dir="$1" regex="$2" what="$3"
  [[ -d "$dir" ]] || return 0
  local hits
  hits=$(grep -rnE --include='*.h' --include='*.cc' --exclude='*_test.cc' --exclude-dir=testing \
    "^[[:space:]]*#[[:space:]]*include[[:space:]]*[<\"]($regex)" "$dir" 2>/dev/null)
  if [[ -n "$hits" ]]; then
    fail "$dir includes $what:"
    echo "$hits" | sed 's/^/    /'
  fi
}

# forbid_link TARGET REGEX WHAT: TARGET's link closure has no library
# matching REGEX.
forbid_link() {
  local target="$1" regex="$2" what="$3"
  local file="$closures/$target.txt"
  if [[ ! -f "$file" ]]; then
    fail "no link closure for $target at $file (CMake writes it at configure time)"
    return
  fi
  local hits
  hits=$(tr ';' '\n' <"$file" | grep -E "^($regex)$")
  if [[ -n "$hits" ]]; then
    fail "$target links $what: $(echo "$hits" | tr '\n' ' ')"
  fi
}

check_sources() {
  local src="$1"
  local transports='grpc/|grpcpp/|grpc\+\+/|httplib|sqlite3'
  forbid "$src/core" 'drivers/|daemon/|tools/|clients/' "a higher layer"
  forbid "$src/core" "$transports|google/protobuf/|seekmap/v1/" "a transport, SQLite or protobuf"
  forbid "$src/drivers" 'daemon/|tools/|clients/' "a higher layer"
  forbid "$src/drivers" "$transports|seekmap/v1/" "a transport, SQLite or the API protos"
  forbid "$src/daemon/runtime" \
    'daemon/(store|convert|config|service|grpc|rest|app)/' "a layer above the runtime"
  forbid "$src/daemon/runtime" "$transports" "gRPC, HTTP or SQLite"
  forbid "$src/daemon/convert" 'grpc/|grpcpp/|httplib|daemon/(service|grpc|rest|app)/' \
    "a transport or a layer above it"
  forbid "$src/daemon/service" 'grpc/|grpcpp/|httplib|sqlite3|daemon/(grpc|rest|app)/' \
    "a transport, SQLite or a layer above it"
}

check_links() {
  local servers='seekmap_grpc_server|seekmap_rest_server|seekmap_app|PkgConfig::HTTPLIB|PkgConfig::SYSTEMD'
  local transports='gRPC::grpc\+\+|gRPC::grpc|gRPC::grpc\+\+_reflection|seekmap_proto_grpc|PkgConfig::HTTPLIB|SQLite::SQLite3|seekmap_store'
  forbid_link seekmap-eval "$servers" "a server"
  forbid_link seekmap_service "$servers|gRPC::grpc\+\+|seekmap_proto_grpc" "a server or gRPC"
  forbid_link seekmap_convert "$servers|gRPC::grpc\+\+|seekmap_proto_grpc" "a server or gRPC"
  forbid_link seekmap_runtime "$transports" "a transport or SQLite"
  for lib in seekmap_common seekmap_sensors seekmap_slam seekmap_pose_graph seekmap_mapping \
    seekmap_navgraph seekmap_navigation seekmap_search seekmap_rooms seekmap_vision; do
    forbid_link "$lib" "$transports|protobuf::libprotobuf|seekmap_proto" "a transport or protobuf"
  done
  for lib in seekmap_device_interfaces seekmap_replay seekmap_sim; do
    forbid_link "$lib" "$transports|seekmap_proto" "a transport or the API protos"
  done
}

if [[ "${1:-}" == "--self-test" ]]; then
  # A tree with one violation of each kind must fail the check.
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  mkdir -p "$tmp/src/core/x" "$tmp/src/daemon/runtime" "$tmp/links"
  echo '#include "daemon/runtime/mapper.h"' >"$tmp/src/core/x/a.h"
  echo '#include <grpcpp/grpcpp.h>' >"$tmp/src/daemon/runtime/b.cc"
  echo 'seekmap_runtime;seekmap_grpc_server' >"$tmp/links/seekmap-eval.txt"
  out=$(bash "$0" "$tmp/src" "$tmp/links")
  status=$?
  if [[ $status -eq 0 ]]; then
    echo "self-test: a tree with violations passed the check"
    exit 1
  fi
  for expected in "core includes a higher layer" "runtime includes gRPC" "seekmap-eval links a server"; do
    if ! grep -q "$expected" <<<"$out"; then
      echo "self-test: the check did not report '$expected':"
      echo "$out"
      exit 1
    fi
  done
  echo "self-test: every violation was caught"
  exit 0
fi

src="${1:?usage: layers_test.sh SOURCE_DIR LINK_CLOSURE_DIR}"
closures="${2:?usage: layers_test.sh SOURCE_DIR LINK_CLOSURE_DIR}"
check_sources "$src"
check_links
if [[ $failures -gt 0 ]]; then
  echo "$failures layer violation(s); see docs/architecture.md"
  exit 1
fi
echo "layers: the rule holds (sources and link closures)"

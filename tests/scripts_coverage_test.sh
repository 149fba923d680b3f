#!/usr/bin/env bash
# scripts_coverage_test.sh [SOURCE_DIR]
#
# Checks that clients/scripts/ keeps up with the API:
#  - every `rpc Name(` of proto/seekmap/v1/*.proto and of the gRPC health
#    service (Check and Watch) is mentioned as `package.Service/Name` by a script;
#  - clients/scripts/README.md lists every file in clients/scripts/;
#  - every script is executable, uses `set -euo pipefail`, checks for grpcurl
#    (itself or in a helper it sources); helpers (_*.sh, such as _common.sh,
#    sourced and not run) parse (bash -n);
#  - every script parses (bash -n), answers --help, exits 127 with a message
#    when grpcurl is missing, and, with a fake grpcurl that records its
#    arguments, calls an RPC of the API with a -d body that is valid JSON.
# SOURCE_DIR defaults to $SEEKMAP_SOURCE_DIR, else the repository this file is in.
# Prints one line per failure and a closing "N passed, N failed" line.
set -euo pipefail

root=${1:-${SEEKMAP_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}}
scripts_dir=$root/clients/scripts
readme=$scripts_dir/README.md

passed=0
failed=0
pass() { passed=$((passed + 1)); }
fail() {
  echo "FAIL: $*"
  failed=$((failed + 1))
}
finish() {
  echo "scripts_coverage_test: $passed passed, $failed failed"
  if [[ $failed -eq 0 ]]; then exit 0; fi
  exit 1
}

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# --- The RPCs of the API ------------------------------------------------------
protos=("$root"/proto/seekmap/v1/*.proto "$root/proto/grpc/health/v1/health.proto")
rpcs=()
while IFS= read -r rpc; do rpcs+=("$rpc"); done < <(awk '
  FNR == 1 { pkg = ""; svc = "" }
  /^[[:space:]]*package[[:space:]]/ { pkg = $2; sub(/;.*/, "", pkg) }
  /^[[:space:]]*service[[:space:]]/ { svc = $2; sub(/\{.*/, "", svc) }
  /^[[:space:]]*rpc[[:space:]]+[A-Za-z_][A-Za-z0-9_]*[[:space:]]*\(/ {
    name = $0
    sub(/^[[:space:]]*rpc[[:space:]]+/, "", name)
    sub(/[[:space:]]*\(.*/, "", name)
    print pkg "." svc "/" name
  }' "${protos[@]}")

# Guard against an extraction that silently finds nothing.
if [[ ${#rpcs[@]} -ge 14 ]] && printf '%s\n' "${rpcs[@]}" |
  grep -qx 'seekmap.v1.RoomService/LabelRoom'; then
  pass
else
  fail "found only ${#rpcs[@]} RPCs in ${protos[*]}: ${rpcs[*]}"
fi

# Scripts are the *.sh files; _*.sh files are helpers the scripts source.
scripts=()
libs=()
for f in "$scripts_dir"/*.sh; do
  [[ -e $f ]] || continue
  if [[ ${f##*/} == _* ]]; then libs+=("$f"); else scripts+=("$f"); fi
done
[[ ${#scripts[@]} -gt 0 ]] || {
  fail "no scripts in $scripts_dir"
  finish
}

for rpc in "${rpcs[@]}"; do
  if grep -qF -- "$rpc" "${scripts[@]}"; then
    pass
  else
    fail "no script in clients/scripts/ calls $rpc"
  fi
done

# --- README and script hygiene -------------------------------------------------
if [[ -f $readme ]]; then
  pass
  for f in "$scripts_dir"/*; do
    name=${f##*/}
    [[ $name == README.md ]] && continue
    if grep -qF -- "\`$name" "$readme"; then pass; else fail "README.md does not list $name"; fi
  done
else
  fail "missing $readme"
fi

# checks_grpcurl SCRIPT: SCRIPT has the grpcurl check, or sources a helper that has it.
checks_grpcurl() {
  local lib lib_re
  grep -qF 'command -v grpcurl' "$1" && return 0
  for lib in "${libs[@]}"; do
    lib_re=${lib##*/}
    lib_re=${lib_re//./\\.}
    if grep -qE "^[[:space:]]*(source|\.)[[:space:]].*/$lib_re\"?[[:space:]]*$" "$1" &&
      grep -qF 'command -v grpcurl' "$lib"; then
      return 0
    fi
  done
  return 1
}

for f in "${libs[@]}"; do
  if bash -n "$f" 2>"$tmp/syntax"; then pass; else fail "${f##*/}: $(cat "$tmp/syntax")"; fi
done

for f in "${scripts[@]}"; do
  name=${f##*/}
  if [[ -x $f ]]; then pass; else fail "$name is not executable"; fi
  if grep -qx 'set -euo pipefail' "$f"; then pass; else fail "$name lacks 'set -euo pipefail'"; fi
  if checks_grpcurl "$f"; then pass; else fail "$name does not check for grpcurl"; fi
  if bash -n "$f" 2>"$tmp/syntax"; then pass; else fail "$name: $(cat "$tmp/syntax")"; fi
  if "$f" --help >"$tmp/help" 2>&1 && grep -q "^usage: $name" "$tmp/help"; then
    pass
  else
    fail "$name --help: $(cat "$tmp/help")"
  fi
done

# --- Behaviour with and without grpcurl ----------------------------------------
# Arguments that make each script call its RPC. A script missing here is only
# checked for --help above.
declare -A sample_args=(
  [get_status.sh]=""
  [list_rooms.sh]=""
  [label_room.sh]="3 living room"
  [clear_label.sh]="3"
  [list_objects.sh]=""
  [get_object.sh]="cup"
  [rename_object.sh]="7 coffee mug"
  [delete_object.sh]="7"
  [list_maps.sh]=""
  [save_map.sh]="flat --overwrite"
  [load_map.sh]="flat"
  [delete_map.sh]="flat"
  [health_check.sh]=""
  [watch_health.sh]=""
  [list_services.sh]=""
)
# Scripts whose usage needs arguments: run without any they must exit 2.
needs_args=(label_room.sh clear_label.sh get_object.sh rename_object.sh delete_object.sh
  load_map.sh delete_map.sh)

# A PATH holding bash only (and dirname, which the scripts use to find
# _common.sh), so grpcurl is surely missing.
mkdir -p "$tmp/nogrpcurl" "$tmp/fake"
ln -s "$(command -v bash)" "$tmp/nogrpcurl/bash"
ln -s "$(command -v dirname)" "$tmp/nogrpcurl/dirname"

# A fake grpcurl: appends its arguments (one per line, then "--") to $FAKE_LOG
# and fails if a -d body is not valid JSON.
json_checker=""
if command -v python3 >/dev/null 2>&1; then
  json_checker="python3 -c 'import json,sys; json.loads(sys.argv[1])'"
elif command -v jq >/dev/null 2>&1; then
  json_checker="jq -e . <<<"
fi
cat >"$tmp/fake/grpcurl" <<FAKE
#!/usr/bin/env bash
printf '%s\n' "\$@" -- >>"\$FAKE_LOG"
while [[ \$# -gt 0 ]]; do
  if [[ \$1 == -d && -n "$json_checker" ]]; then
    $json_checker "\$2" >/dev/null 2>&1 || { echo "invalid JSON: \$2" >&2; exit 9; }
  fi
  shift
done
FAKE
chmod +x "$tmp/fake/grpcurl"

for name in "${needs_args[@]}"; do
  [[ -x $scripts_dir/$name ]] || continue
  rc=0
  "$scripts_dir/$name" >/dev/null 2>"$tmp/err" || rc=$?
  if [[ $rc -eq 2 ]] && grep -q "^usage: $name" "$tmp/err"; then
    pass
  else
    fail "$name without arguments: exit $rc (want 2 and a usage line): $(cat "$tmp/err")"
  fi
done

for f in "${scripts[@]}"; do
  name=${f##*/}
  [[ -v "sample_args[$name]" ]] || continue
  read -r -a args <<<"${sample_args[$name]}"

  rc=0
  PATH=$tmp/nogrpcurl "$f" "${args[@]}" >/dev/null 2>"$tmp/err" || rc=$?
  if [[ $rc -eq 127 ]] && grep -q 'grpcurl' "$tmp/err"; then
    pass
  else
    fail "$name without grpcurl: exit $rc (want 127 and a message): $(cat "$tmp/err")"
  fi

  rc=0
  : >"$tmp/log"
  FAKE_LOG=$tmp/log PATH=$tmp/fake:$PATH SEEKMAP_SERVER=127.0.0.1:1 \
    "$f" "${args[@]}" >/dev/null 2>"$tmp/err" || rc=$?
  if [[ $rc -ne 0 ]]; then
    fail "$name ${args[*]} with a fake grpcurl: exit $rc: $(cat "$tmp/err")"
    continue
  fi
  called_api=false
  while IFS= read -r word; do
    for rpc in "${rpcs[@]}" list describe; do
      [[ $word == "$rpc" ]] && called_api=true
    done
  done <"$tmp/log"
  if $called_api && grep -qx -- '-plaintext' "$tmp/log" && grep -qx '127.0.0.1:1' "$tmp/log"; then
    pass
  else
    fail "$name ${args[*]}: grpcurl was not called with -plaintext, \$SEEKMAP_SERVER and an" \
      "RPC of the API: $(tr '\n' ' ' <"$tmp/log")"
  fi
done

finish

#!/usr/bin/env bash
# Checks the systemd packaging of seekmapd without systemd as PID 1:
#   (a) `systemd-analyze verify` on the unit (ExecStart pointed at the built
#       binary), sysusers.d snippet applied to a scratch root, tmpfiles.d
#       snippet applied to the same scratch root;
#   (b) `systemd-analyze security --offline=yes`: overall exposure <= 3.0;
#   (c) required settings present, forbidden ones absent.
# Usage: systemd_unit_test.sh [PATH_TO_BUILT_SEEKMAPD]
# The files are found relative to this script (../../systemd/); set SRC_DIR
# to check another tree.
# Exit status 0 = all checks passed.

set -uo pipefail

readonly MAX_EXPOSURE="3.0"
SRC_DIR="${SRC_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
readonly UNIT="${SRC_DIR}/systemd/seekmapd.service"
readonly SYSUSERS="${SRC_DIR}/systemd/seekmapd.sysusers"
readonly TMPFILES="${SRC_DIR}/systemd/seekmapd.tmpfiles"
BINARY="${1:-}"

failures=0
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
info() { echo "      $*"; }
indent() { sed 's/^/      | /'; }  # stdin -> stdout, quoted tool output
# expect DESCRIPTION_OK DESCRIPTION_FAIL COMMAND...: pass or fail on COMMAND.
expect() {
  local ok="$1" bad="$2"
  shift 2
  if "$@"; then pass "${ok}"; else fail "${bad}"; fi
}

for tool in systemd-analyze systemd-sysusers systemd-tmpfiles; do
  if ! command -v "${tool}" >/dev/null; then
    echo "FAIL: ${tool} not found (install systemd)"
    exit 2
  fi
done
for f in "${UNIT}" "${SYSUSERS}" "${TMPFILES}"; do
  [[ -f "${f}" ]] || { echo "FAIL: missing ${f}"; exit 2; }
done
echo "systemd: $(systemd-analyze --version | head -n1)"

WORK="$(mktemp -d)"
trap 'rm -rf "${WORK}"' EXIT
# No colours or pager in the parsed output.
export SYSTEMD_COLORS=0 SYSTEMD_PAGER='' SYSTEMD_LOG_COLOR=0

# --- (a) systemd-analyze verify -------------------------------------------
# verify refuses an ExecStart= binary that does not exist, so verify a copy
# whose ExecStart points at the built binary (or /bin/true before it exists).
if [[ -n "${BINARY}" && -x "${BINARY}" ]]; then
  BINARY="$(realpath "${BINARY}")"
  echo "verify: ExecStart -> ${BINARY}"
else
  echo "verify: built binary '${BINARY}' does not exist yet; ExecStart -> /bin/true for the verify run"
  BINARY=/bin/true
fi
mkdir -p "${WORK}/unit"
sed "s#^ExecStart=/usr/bin/seekmapd #ExecStart=${BINARY} #" "${UNIT}" \
  > "${WORK}/unit/seekmapd.service"
if ! grep -q "^ExecStart=${BINARY} " "${WORK}/unit/seekmapd.service"; then
  fail "could not rewrite ExecStart= (expected it to start with /usr/bin/seekmapd)"
fi
# --recursive-errors=no: judge only our unit, not whatever other units the
# host has installed (verify loads the default dependencies of the unit).
# --man=no: Documentation= man pages need not be installed on a build host.
verify_out="$(systemd-analyze verify --recursive-errors=no --man=no \
  "${WORK}/unit/seekmapd.service" 2>&1)"
verify_rc=$?
echo "verify output (rc=${verify_rc}):"
if [[ -n "${verify_out}" ]]; then indent <<<"${verify_out}"; else info "| (none)"; fi
if [[ ${verify_rc} -ne 0 ]]; then
  fail "systemd-analyze verify exited ${verify_rc}"
elif grep -q 'seekmapd' <<<"${verify_out}"; then
  # Warnings (unknown keys, bad values) are printed but do not change rc.
  fail "systemd-analyze verify warned about our unit"
else
  pass "systemd-analyze verify"
fi

# --- (a) sysusers.d --------------------------------------------------------
# systemd 252 has `systemd-sysusers --dry-run` (acts on the host's /etc, so
# only shows what would happen) but tmpfiles has no dry run; the real check
# applies both snippets to a scratch root. The scratch /etc/group holds
# dialout and video as on Debian (basic.conf), so the `m` lines must add the
# user to existing groups.
echo "sysusers --dry-run (host /etc, informational):"
systemd-sysusers --dry-run "${SYSUSERS}" 2>&1 | indent
ROOT="${WORK}/root"
mkdir -p "${ROOT}/etc"
printf 'dialout:x:20:\nvideo:x:44:\n' > "${ROOT}/etc/group"
echo "sysusers --root=SCRATCH:"
if sysusers_out="$(systemd-sysusers --root="${ROOT}" "${SYSUSERS}" 2>&1)"; then
  indent <<<"${sysusers_out}"
  pw="$(grep '^seekmap:' "${ROOT}/etc/passwd" || true)"
  if [[ -z "${pw}" ]]; then
    fail "sysusers: no seekmap user in scratch /etc/passwd"
  else
    info "passwd: ${pw}"
    uid="$(cut -d: -f3 <<<"${pw}")"
    home="$(cut -d: -f6 <<<"${pw}")"
    expect "sysusers: seekmap is a system user (uid ${uid})" \
      "sysusers: seekmap uid ${uid} is not a system uid" test "${uid}" -lt 1000
    expect "sysusers: home is /var/lib/seekmap" \
      "sysusers: home is '${home}', want /var/lib/seekmap" test "${home}" = /var/lib/seekmap
  fi
  expect "sysusers: group seekmap exists" "sysusers: no seekmap group" \
    grep -q '^seekmap:' "${ROOT}/etc/group"
  for g in dialout video; do
    line="$(grep "^${g}:" "${ROOT}/etc/group" || true)"
    info "group: ${line}"
    if [[ "$(cut -d: -f4 <<<"${line}")" =~ (^|,)seekmap(,|$) ]]; then
      pass "sysusers: seekmap is a member of ${g}"
    else
      fail "sysusers: seekmap is not a member of ${g}"
    fi
  done
else
  indent <<<"${sysusers_out}"
  fail "systemd-sysusers --root failed"
fi

# --- (a) tmpfiles.d --------------------------------------------------------
# Owners can only be applied as root; otherwise apply a copy with the owner
# columns blanked (checks syntax, paths and modes) and check owners as text.
tmpfiles_conf="${TMPFILES}"
check_owner=1
if [[ ${EUID} -ne 0 ]]; then
  info "not root: owners are checked in the file text, not applied"
  tmpfiles_conf="${WORK}/tmpfiles-no-owner.conf"
  sed -E 's/^(d[[:space:]]+[^[:space:]]+[[:space:]]+[0-7]+)[[:space:]]+[^[:space:]]+[[:space:]]+[^[:space:]]+/\1 - -/' \
    "${TMPFILES}" > "${tmpfiles_conf}"
  check_owner=0
fi
echo "tmpfiles --root=SCRATCH --create:"
if tmpfiles_out="$(systemd-tmpfiles --root="${ROOT}" --create "${tmpfiles_conf}" 2>&1)"; then
  if [[ -n "${tmpfiles_out}" ]]; then indent <<<"${tmpfiles_out}"; fi
  seekmap_uid="$(grep '^seekmap:' "${ROOT}/etc/passwd" | cut -d: -f3)"
  seekmap_gid="$(grep '^seekmap:' "${ROOT}/etc/group" | cut -d: -f3)"
  # path, mode, uid, gid
  while read -r path mode want_uid want_gid; do
    if [[ ! -d "${ROOT}${path}" ]]; then
      fail "tmpfiles: ${path} not created"
      continue
    fi
    read -r got_mode got_uid got_gid < <(stat -c '%a %u %g' "${ROOT}${path}")
    info "tmpfiles: ${path} mode ${got_mode} uid ${got_uid} gid ${got_gid}"
    expect "tmpfiles: ${path} mode ${mode}" "tmpfiles: ${path} mode ${got_mode}, want ${mode}" \
      test "${got_mode}" = "${mode}"
    if [[ ${check_owner} -eq 1 ]]; then
      expect "tmpfiles: ${path} owner ${want_uid}:${want_gid}" \
        "tmpfiles: ${path} owner ${got_uid}:${got_gid}, want ${want_uid}:${want_gid}" \
        test "${got_uid}:${got_gid}" = "${want_uid}:${want_gid}"
    fi
  done <<EOF
/var/lib/seekmap 700 ${seekmap_uid} ${seekmap_gid}
/etc/seekmap 755 0 0
EOF
  if [[ ${check_owner} -eq 0 ]]; then
    expect "tmpfiles: /var/lib/seekmap owner seekmap:seekmap (text)" \
      "tmpfiles: /var/lib/seekmap line lacks 0700 seekmap seekmap" \
      grep -Eq '^d[[:space:]]+/var/lib/seekmap[[:space:]]+0700[[:space:]]+seekmap[[:space:]]+seekmap' "${TMPFILES}"
    expect "tmpfiles: /etc/seekmap owner root:root (text)" \
      "tmpfiles: /etc/seekmap line lacks 0755 root root" \
      grep -Eq '^d[[:space:]]+/etc/seekmap[[:space:]]+0755[[:space:]]+root[[:space:]]+root' "${TMPFILES}"
  fi
else
  indent <<<"${tmpfiles_out}"
  fail "systemd-tmpfiles --root --create failed"
fi

# --- (b) systemd-analyze security --offline=yes ------------------------------
# Run on the unit as shipped (offline mode does not need the binary).
security_out="$(systemd-analyze security --offline=yes "${UNIT}" 2>&1)"
security_rc=$?
echo "security: remaining exposure items:"
grep '✗' <<<"${security_out}" | sed -E 's/[[:space:]]{2,}/  /g' | indent
score="$(sed -nE 's/^.*Overall exposure level for [^:]+: ([0-9]+(\.[0-9]+)?).*$/\1/p' <<<"${security_out}" | tail -n1)"
if [[ ${security_rc} -ne 0 || -z "${score}" ]]; then
  indent <<<"${security_out}"
  fail "systemd-analyze security failed (rc=${security_rc}) or printed no overall score"
else
  echo "security: overall exposure ${score} (limit ${MAX_EXPOSURE})"
  if awk -v s="${score}" -v m="${MAX_EXPOSURE}" 'BEGIN { exit !(s <= m) }'; then
    pass "systemd-analyze security exposure ${score} <= ${MAX_EXPOSURE}"
  else
    fail "systemd-analyze security exposure ${score} > ${MAX_EXPOSURE}"
  fi
fi

# --- (c) required and forbidden settings -------------------------------------
require() {  # require DESCRIPTION EXTENDED_REGEX
  expect "unit has $1" "unit lacks $1" grep -Eq "$2" "${UNIT}"
}
forbid() {   # forbid DESCRIPTION EXTENDED_REGEX
  if grep -Eq "$2" "${UNIT}"; then fail "unit must not have $1"; else pass "unit has no $1"; fi
}
readonly YES='(yes|true|on|1)[[:space:]]*$'
require "Type=notify" '^Type=notify[[:space:]]*$'
require "NotifyAccess=main" '^NotifyAccess=main[[:space:]]*$'
require "WatchdogSec=" '^WatchdogSec=[0-9]'
require "Restart=on-failure" '^Restart=on-failure[[:space:]]*$'
require "SupplementaryGroups= with dialout" '^SupplementaryGroups=.*\bdialout\b'
require "SupplementaryGroups= with video" '^SupplementaryGroups=.*\bvideo\b'
require "StateDirectory=" '^StateDirectory=seekmap[[:space:]]*$'
require "ConfigurationDirectory=" '^ConfigurationDirectory=seekmap[[:space:]]*$'
require "DevicePolicy=closed" '^DevicePolicy=closed[[:space:]]*$'
for dev in ttyS ttyUSB ttyACM video4linux; do
  require "DeviceAllow=char-${dev} rw" "^DeviceAllow=char-${dev}[[:space:]]+rw[[:space:]]*$"
done
require "ProtectSystem=strict" '^ProtectSystem=strict[[:space:]]*$'
require "NoNewPrivileges=yes" "^NoNewPrivileges=${YES}"
require "UMask=0077" '^UMask=0077[[:space:]]*$'
# PrivateDevices=yes hides the serial ports and cameras.
forbid "PrivateDevices=yes" "^PrivateDevices=${YES}"
# RestrictRealtime=yes would make the optional SCHED_FIFO loops fail.
forbid "RestrictRealtime=yes" "^RestrictRealtime=${YES}"

echo
if [[ ${failures} -eq 0 ]]; then
  echo "OK: all systemd unit checks passed (exposure ${score:-?})"
  exit 0
fi
echo "FAILED: ${failures} check(s)"
exit 1

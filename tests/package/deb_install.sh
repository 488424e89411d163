#!/usr/bin/env bash
# ctest package_deb_install: the amd64 package of this build installs with dpkg -i, gives a
# working, correctly-versioned ivpf-fw that runs as the service's user with the service's exact
# command line and exits 1 with a clear message when its CAN interface is missing, declares every
# shared library the binary needs, and removes and purges without leaving anything behind.
# The machine is restored whatever happens (trap). Needs root (CI is): exit 77 (skipped) otherwise,
# and when an ivpf-fw package or an `ivpf` user is already there (not ours to touch).
#   deb_install.sh BUILD_DIR VERSION
set -euo pipefail
build=$1
version=$2
fail() { echo "FAIL: $*"; exit 1; }
# True while dpkg knows the package in any state but not-installed (captured, not piped: pipefail).
known() { local st; st=$(dpkg-query -W -f='${Status}' ivpf-fw 2>/dev/null) || return 1; [ -n "$st" ] && [[ "$st" != *not-installed ]]; }

[ "$(id -u)" -eq 0 ] || { echo "SKIP: dpkg -i needs root"; exit 77; }
if known; then
  echo "SKIP: an ivpf-fw package is already on this machine ($(dpkg-query -W -f='${Version} ${Status}' ivpf-fw))"
  exit 77
fi
if getent passwd ivpf >/dev/null || getent group ivpf >/dev/null; then
  echo "SKIP: a user or group 'ivpf' exists that the package did not make"
  exit 77
fi

# The package, fresh from this build (cpack installs what is built; the install does not rebuild).
(cd "$build" && cpack -G DEB --config CPackConfig.cmake > "$build/packages-cpack.log" 2>&1) \
  || { cat "$build/packages-cpack.log"; fail "cpack"; }
deb=$build/packages/ivpf-fw_${version}_amd64.deb
[ -f "$deb" ] || fail "no $deb"
echo "package: $(basename "$deb"), $(stat -c %s "$deb") bytes"

watched=(/etc/ivpf /etc/systemd/system /lib/systemd/system /usr/lib/sysusers.d /usr/libexec/ivpf-fw /usr/share/doc/ivpf-fw /var/lib/ivpf /usr/bin/ivpf-fw)
snapshot() {
  for p in "${watched[@]}"; do
    [ -e "$p" ] && find "$p" -printf '%p %y %m %U:%G\n'
  done | sort
  getent passwd ivpf || true
  getent group ivpf || true
}
before=$(snapshot)

dpkg_retry() {  # another engineer's apt may hold the lock for a while
  local i
  for i in $(seq 60); do
    if out=$(dpkg "$@" 2>&1); then printf '%s\n' "$out"; return 0; fi
    if ! grep -q 'lock' <<<"$out"; then printf '%s\n' "$out"; return 1; fi
    sleep 2
  done
  printf '%s\n' "$out"
  return 1
}
cleanup() {
  if known; then
    dpkg_retry --purge ivpf-fw >/dev/null || echo "WARNING: could not purge ivpf-fw"
  fi
}
trap cleanup EXIT

# --- install -------------------------------------------------------------------------------
out=$(dpkg_retry -i "$deb") || { echo "$out"; fail "dpkg -i"; }
grep -q 'systemctl enable --now ivpf-fw' <<<"$out" || { echo "$out"; fail "postinst did not say how to start the service"; }
[ "$(dpkg-query -W -f='${Status} ${Version}' ivpf-fw)" = "install ok installed $version" ] || fail "dpkg status: $(dpkg-query -W -f='${Status} ${Version}' ivpf-fw)"
for f in /usr/bin/ivpf-fw /etc/ivpf/ivpf-fw.yaml /etc/ivpf/bus.yml /etc/ivpf/can.conf /etc/ivpf/eds/ivpf_cia402_drive.eds \
         /lib/systemd/system/ivpf-fw.service /lib/systemd/system/ivpf-can@.service /usr/lib/sysusers.d/ivpf-fw.conf \
         /usr/libexec/ivpf-fw/ivpf-can /usr/share/doc/ivpf-fw/deploy.md; do
  [ -f "$f" ] || fail "$f not installed"
done
[ -x /usr/bin/ivpf-fw ] || fail "/usr/bin/ivpf-fw not executable"
[ -x /usr/libexec/ivpf-fw/ivpf-can ] || fail "/usr/libexec/ivpf-fw/ivpf-can not executable"
conffiles=$(dpkg-query -W -f='${Conffiles}\n' ivpf-fw | awk 'NF {print $1}' | sort | tr '\n' ' ')
[ "$conffiles" = "/etc/ivpf/bus.yml /etc/ivpf/can.conf /etc/ivpf/eds/ivpf_cia402_drive.eds /etc/ivpf/ivpf-fw.yaml " ] \
  || fail "conffiles: '$conffiles'"
echo "ok: installed, conffiles: $conffiles"

# The service's user: a system account without a login shell.
IFS=: read -r _ _ uid _ _ home shell < <(getent passwd ivpf) || fail "no user ivpf after install"
[ "$uid" -lt 1000 ] && [ "$uid" -gt 0 ] || fail "ivpf's uid $uid is not a system uid"
[ "$shell" = /usr/sbin/nologin ] || fail "ivpf's shell is $shell"
echo "ok: system user ivpf (uid $uid, home $home, shell $shell)"

# Version from one place: the package's and the binary's.
[ "$(/usr/bin/ivpf-fw --version)" = "ivpf-fw $version" ] || fail "--version says '$(/usr/bin/ivpf-fw --version)', the package $version"
echo "ok: ivpf-fw --version = $version"

# Every DT_NEEDED library comes from a package the Depends field names.
depends=$(dpkg-query -W -f='${Depends}' ivpf-fw)
# The linker cache read once: `ldconfig -p | awk '... exit'` lets awk close the pipe early, and
# ldconfig's SIGPIPE then failed the script silently under pipefail (seen in a fresh-clone run).
ld_cache=$(ldconfig -p)
while read -r lib; do
  path=$(awk -v l="$lib" '$1 == l && /x86-64/ {print $NF; exit}' <<<"$ld_cache")
  [ -n "$path" ] || fail "$lib: not found by ldconfig"
  owner=$(dpkg -S "$(readlink -f "$path")" 2>/dev/null | head -1 | cut -d: -f1) || true
  [ -n "$owner" ] || owner=$(dpkg -S "$path" 2>/dev/null | head -1 | cut -d: -f1) || true
  [ -n "$owner" ] || fail "$lib ($path): no package owns it"
  names=$(sed 's/, /\n/g; s/ ([^)]*)//g' <<<"$depends")
  grep -qxF "$owner" <<<"$names" || fail "$lib is in $owner, which Depends does not name: $depends"
  echo "ok: $lib <- $owner"
done < <(readelf -d /usr/bin/ivpf-fw | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
grep -q 'iproute2' <<<"$depends" || fail "Depends lacks iproute2 (ivpf-can@.service runs ip): $depends"

# The installed units as systemd would load them.
vout=$(systemd-analyze verify --man=no ivpf-fw.service ivpf-can@can0.service 2>&1) || fail "systemd-analyze verify: $vout"
[ -z "$vout" ] || fail "systemd-analyze verify: $vout"
echo "ok: systemd-analyze verify of the installed units"

# The service's command line, as the service's user, without its CAN interface: exit 1, one
# clear error line, at the journal's error priority when stderr is the journal.
cmdline=$(sed -n 's/^ExecStart=//p' /lib/systemd/system/ivpf-fw.service)
iface=$(sed -n 's/^can: *\([a-z0-9]*\).*/\1/p' /etc/ivpf/ivpf-fw.yaml)
extra=()
if ip link show "$iface" >/dev/null 2>&1; then
  iface=ivpfmissing0
  extra=(--can "$iface")
fi
err=$(mktemp)
set +e
# shellcheck disable=SC2086  # the unit's command line, word-split as systemd does
JOURNAL_STREAM=$(stat -c '%d:%i' "$err") timeout 20 setpriv --reuid=ivpf --regid=ivpf --clear-groups $cmdline "${extra[@]}" 2>"$err"
rc=$?
set -e
msg=$(cat "$err")
rm -f "$err"
[ $rc -eq 1 ] || fail "exit $rc (want 1) without $iface: $msg"
grep -qx "<3>ivpf-fw: error: CAN interface $iface does not exist (.*" <<<"$msg" || fail "message: $msg"
grep -q 'EDS checked' <<<"$msg" || fail "the bus file and EDS in /etc/ivpf were not read: $msg"
echo "ok: as user ivpf, '$cmdline' exits 1: $(tail -1 <<<"$msg")"

# Enabling is one command and removal undoes it.
systemctl enable ivpf-fw.service >/dev/null 2>&1 || fail "systemctl enable ivpf-fw"
[ -L /etc/systemd/system/multi-user.target.wants/ivpf-fw.service ] || fail "enable made no link"

# --- remove: conffiles stay (with the operator's change), everything else goes ---------------
echo "IVPF_CAN_BITRATE=500000   # changed by the test" >> /etc/ivpf/can.conf
out=$(dpkg_retry -r ivpf-fw) || { echo "$out"; fail "dpkg -r"; }
[ "$(dpkg-query -W -f='${Status}' ivpf-fw)" = "deinstall ok config-files" ] || fail "after -r: $(dpkg-query -W -f='${Status}' ivpf-fw)"
[ ! -e /usr/bin/ivpf-fw ] && [ ! -e /lib/systemd/system/ivpf-fw.service ] || fail "files left after dpkg -r"
[ ! -e /etc/systemd/system/multi-user.target.wants/ivpf-fw.service ] || fail "the enable link is left after dpkg -r"
grep -q 'changed by the test' /etc/ivpf/can.conf || fail "dpkg -r lost the changed conffile"
echo "ok: dpkg -r: binary, units and enable link gone, changed conffile kept"

# --- purge: nothing left ---------------------------------------------------------------------
out=$(dpkg_retry --purge ivpf-fw) || { echo "$out"; fail "dpkg --purge"; }
if known; then fail "still known to dpkg after purge"; fi
after=$(snapshot)
if [ "$before" != "$after" ]; then
  diff <(echo "$before") <(echo "$after") || true
  fail "the machine differs after purge"
fi
echo "ok: dpkg --purge: /etc/ivpf, the user and group, /var/lib/ivpf gone; watched paths as before the install"

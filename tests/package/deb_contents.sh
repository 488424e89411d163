#!/usr/bin/env bash
# ctest package_deb_contents: the package of this build (arm64 in the aarch64 build, amd64 in the
# host one) has the expected files and nothing else, an ivpf-fw binary for the package's
# architecture (stripped), the conffiles and maintainer scripts, Depends covering every shared
# library the binary needs (in the arm64 dpkg database, multiarch), and the binary runs (through
# qemu-user when cross-built): --version matches the package, a missing CAN interface is exit 1.
#   deb_contents.sh BUILD_DIR VERSION DEB_ARCH [EMULATOR...]
set -euo pipefail
build=$1
version=$2
arch=$3
shift 3
emulator=("$@")
fail() { echo "FAIL: $*"; exit 1; }

(cd "$build" && cpack -G DEB --config CPackConfig.cmake > "$build/packages-cpack.log" 2>&1) \
  || { cat "$build/packages-cpack.log"; fail "cpack"; }
deb=$build/packages/ivpf-fw_${version}_${arch}.deb
[ -f "$deb" ] || fail "no $deb"
echo "package: $(basename "$deb"), $(stat -c %s "$deb") bytes"

[ "$(dpkg-deb -f "$deb" Package)" = ivpf-fw ] || fail "Package: $(dpkg-deb -f "$deb" Package)"
[ "$(dpkg-deb -f "$deb" Version)" = "$version" ] || fail "Version: $(dpkg-deb -f "$deb" Version)"
[ "$(dpkg-deb -f "$deb" Architecture)" = "$arch" ] || fail "Architecture: $(dpkg-deb -f "$deb" Architecture)"

# Exactly these files (directories aside).
listing=$(dpkg-deb -c "$deb")
files=$(awk '$1 !~ /^d/ {print $6}' <<<"$listing" | sed 's|^\./|/|' | sort)
expected=$(sort <<'LIST'
/etc/ivpf/bus.yml
/etc/ivpf/can.conf
/etc/ivpf/eds/ivpf_cia402_drive.eds
/etc/ivpf/ivpf-fw.yaml
/lib/systemd/system/ivpf-can@.service
/lib/systemd/system/ivpf-fw.service
/usr/bin/ivpf-ctl
/usr/bin/ivpf-fw
/usr/lib/sysusers.d/ivpf-fw.conf
/usr/libexec/ivpf-fw/ivpf-can
/usr/share/doc/ivpf-fw/README.md
/usr/share/doc/ivpf-fw/can.md
/usr/share/doc/ivpf-fw/deploy.md
/usr/share/doc/ivpf-fw/firmware.md
/usr/share/doc/ivpf-fw/operate.md
LIST
)
if [ "$files" != "$expected" ]; then
  diff <(echo "$expected") <(echo "$files") || true
  fail "dpkg-deb -c lists other files than expected"
fi
grep -q '^-rwxr-xr-x root/root .* \./usr/bin/ivpf-fw$' <<<"$listing" || fail "/usr/bin/ivpf-fw not 0755 root:root"
echo "ok: dpkg-deb -c: the $(wc -l <<<"$files") expected files"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
dpkg-deb -x "$deb" "$tmp/root"
dpkg-deb -e "$deb" "$tmp/control"
bin=$tmp/root/usr/bin/ivpf-fw
case "$arch" in
  arm64) want_machine=AArch64; want_file='ARM aarch64' ;;
  amd64) want_machine='Advanced Micro Devices X86-64'; want_file='x86-64' ;;
  *) fail "no expectation for architecture $arch" ;;
esac
machine=$(readelf -h "$bin" | sed -n 's/^ *Machine: *//p')
[ "$machine" = "$want_machine" ] || fail "ELF machine '$machine', want '$want_machine'"
desc=$(file -b "$bin")
grep -q "$want_file" <<<"$desc" || fail "file: $desc"
grep -q 'stripped' <<<"$desc" && ! grep -q 'not stripped' <<<"$desc" || fail "not stripped: $desc"
sections=$(readelf -S "$bin")
grep -q '\.debug_info' <<<"$sections" && fail "debug info left in the packaged binary"
echo "ok: /usr/bin/ivpf-fw: $desc"

[ "$(tr '\n' ' ' < "$tmp/control/conffiles")" = "/etc/ivpf/ivpf-fw.yaml /etc/ivpf/bus.yml /etc/ivpf/can.conf /etc/ivpf/eds/ivpf_cia402_drive.eds " ] \
  || fail "conffiles: $(cat "$tmp/control/conffiles")"
for s in postinst prerm postrm; do
  [ -x "$tmp/control/$s" ] || fail "no executable $s"
  sh -n "$tmp/control/$s" || fail "$s: shell syntax"
done
echo "ok: conffiles and maintainer scripts"

# Depends names the package of every DT_NEEDED library, looked up for this architecture.
case "$arch" in arm64) triplet=aarch64-linux-gnu ;; amd64) triplet=x86_64-linux-gnu ;; esac
depends=$(dpkg-deb -f "$deb" Depends)
while read -r lib; do
  owner=""
  for d in /lib/$triplet /usr/lib/$triplet; do
    if [ -e "$d/$lib" ]; then
      owner=$(dpkg -S "$(readlink -f "$d/$lib")" 2>/dev/null | head -1 | cut -d: -f1) || true
      [ -n "$owner" ] || owner=$(dpkg -S "$d/$lib" 2>/dev/null | head -1 | cut -d: -f1) || true
      [ -n "$owner" ] && break
    fi
  done
  [ -n "$owner" ] || fail "$lib: no $arch package owns it here"
  names=$(sed 's/, /\n/g; s/ ([^)]*)//g' <<<"$depends")
  grep -qxF "$owner" <<<"$names" || fail "$lib is in $owner, which Depends does not name: $depends"
  echo "ok: $lib <- $owner"
done < <(readelf -d "$bin" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
echo "Depends: $depends"

# It runs: version, and the clear error without its interface.
ver=$("${emulator[@]}" "$bin" --version)
[ "$ver" = "ivpf-fw $version" ] || fail "--version: '$ver'"
set +e
msg=$("${emulator[@]}" "$bin" --config "$tmp/root/etc/ivpf/ivpf-fw.yaml" --bus "$tmp/root/etc/ivpf/bus.yml" \
      --can ivpfmissing0 2>&1)
rc=$?
set -e
[ $rc -eq 1 ] || fail "exit $rc without its interface: $msg"
grep -q 'ivpf-fw: error: CAN interface ivpfmissing0 does not exist' <<<"$msg" || fail "message: $msg"
echo "ok: ${emulator[*]:+${emulator[*]} }ivpf-fw --version = $version; without its interface: $(tail -1 <<<"$msg")"

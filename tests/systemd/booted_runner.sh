#!/usr/bin/env bash
# The booted-system test (ctest systemd_booted, label systemd): a Debian 12 guest with systemd as
# PID 1 under qemu, the package installed with apt, the drive and sensor stand-ins as services,
# and the sequence of tests/systemd/guest.sh in one boot plus the reboot it asks for.
#
#   booted_runner.sh --cache DIR --deb FILE --sim IVPF_SIM --scenario FILE
#
# Image: made once by mmdebstrap from Debian's archive (this machine's apt sources) and cached in
# DIR (base.tar; root.img, vmlinuz, initrd.img made from it, again when the recipe below changes:
# DIR/recipe holds its hash). The guest boots Debian's own kernel and initramfs from the image with the root disk as a
# qcow2 overlay of the cached image (so every run starts from the same system, and the reboot
# keeps what the run installed); a second disk carries the package, ivpf-sim with its shared
# libraries, the scenario and guest.sh. No network in the guest: every dependency of the package
# is in the image. The guest prints IVPF_VM_EXIT=<status> on its serial console and powers off.
# Without qemu, mmdebstrap or the archive the test fails, loudly.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cache=
deb=
sim=
scenario=
while [ $# -gt 0 ]; do
  case "$1" in
    --cache) cache=$2; shift 2 ;;
    --deb) deb=$2; shift 2 ;;
    --sim) sim=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    *) echo "booted_runner: unknown option $1" >&2; exit 2 ;;
  esac
done
for v in cache deb sim scenario; do [ -n "${!v}" ] || { echo "booted_runner: --$v missing" >&2; exit 2; }; done
t_start=$(date +%s.%N)
elapsed() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}'; }
fail() { echo "booted_runner: FAIL: $*" >&2; exit 1; }
for tool in qemu-system-x86_64 qemu-img mmdebstrap mke2fs; do
  command -v "$tool" >/dev/null || fail "$tool missing (scripts/install-deps --vm)"
done
[ -f "$deb" ] || fail "no package $deb (scripts/package, or the package_deb_contents test, makes it)"
[ -x "$sim" ] || fail "no ivpf-sim at $sim"
mkdir -p "$cache"
cache=$(cd "$cache" && pwd)

# --- the image (cached) ----------------------------------------------------------------------
# base.tar: mmdebstrap's system (the slow part: the archive's packages, the kernel and its
# initramfs), remade only when the package list changes; root.img: base.tar with the test's
# units (the recipe below), remade when the recipe changes.
packages=systemd-sysv,udev,iproute2,kmod,procps,can-utils,libyaml-cpp0.7,libinih1,linux-image-amd64,e2fsprogs
sources=/etc/apt/sources.list.d/debian.sources
[ -f "$sources" ] || sources=/etc/apt/sources.list
if [ ! -f "$cache/base.tar" ] || [ "$(cat "$cache/base.packages" 2>/dev/null)" != "$packages" ]; then
  echo "booted_runner: mmdebstrap of Debian 12 ($packages) into $cache/base.tar (first run only)"
  t0=$(date +%s.%N)
  # --format=tar: mmdebstrap picks the format from the name's ending otherwise, and the
  # temporary name's ".part" would give a directory.
  rm -rf "$cache/base.tar" "$cache/base.tar.part" "$cache/root.img"
  mmdebstrap --variant=apt --format=tar --include="$packages" bookworm "$cache/base.tar.part" "$sources" > "$cache/mmdebstrap.log" 2>&1 ||
    { tail -20 "$cache/mmdebstrap.log"; fail "mmdebstrap from Debian's archive failed ($cache/mmdebstrap.log)"; }
  mv "$cache/base.tar.part" "$cache/base.tar"
  echo "$packages" > "$cache/base.packages"
  echo "booted_runner: base system made in $(elapsed "$t0") s ($(du -h "$cache/base.tar" | cut -f1))"
fi
recipe=$(sed -n '/^# --- recipe/,/^# --- end of recipe/p' "$0" | sha256sum | cut -c1-16)
if [ ! -f "$cache/root.img" ] || [ ! -f "$cache/vmlinuz" ] || [ "$(cat "$cache/recipe" 2>/dev/null)" != "$recipe" ]; then
  t0=$(date +%s.%N)
  root=$(mktemp -d "$cache/root.XXXXXX")
  tar -C "$root" --numeric-owner -xf "$cache/base.tar"
# --- recipe: the system the test boots (base.tar plus these)
  echo ivpf-test > "$root/etc/hostname"
  printf '/dev/vda / ext4 defaults 0 1\n' > "$root/etc/fstab"
  chroot "$root" passwd -d root >/dev/null
  mkdir -p "$root/mnt/ivpf-test" "$root/var/lib/ivpf-test"
  cat > "$root/etc/systemd/system/ivpf-test-vcan.service" <<'UNIT'
[Unit]
Description=vcan can0 for the booted-system test
Before=ivpf-can@can0.service
[Service]
Type=oneshot
RemainAfterExit=yes
ExecStart=/sbin/modprobe vcan
ExecStart=/bin/sh -c 'if [ -e /sys/class/net/can0 ] && [ ! -e /sys/devices/virtual/net/can0 ]; then ip link set can0 name canhw0; fi'
ExecStart=/sbin/ip link add dev can0 type vcan
[Install]
WantedBy=multi-user.target
UNIT
  cat > "$root/etc/systemd/system/ivpf-test.service" <<'UNIT'
[Unit]
Description=the booted-system test (tests/systemd/guest.sh)
[Service]
Type=exec
ExecStart=/bin/sh -c "mount -o ro /dev/vdb /mnt/ivpf-test && exec /bin/bash /mnt/ivpf-test/guest.sh"
StandardOutput=tty
StandardError=tty
TTYPath=/dev/ttyS0
TimeoutStartSec=infinity
[Install]
WantedBy=multi-user.target
UNIT
  # The guest's CAN controller (qemu's Kvaser PCIcan, an SJA1000: the kernel's kvaser_pci, with
  # bit timing) is loaded by guest.sh once can0 is the vcan, so it never takes that name.
  printf 'blacklist kvaser_pci\n' > "$root/etc/modprobe.d/ivpf-test.conf"
  systemctl --root="$root" enable ivpf-test-vcan.service ivpf-test.service >/dev/null 2>&1
  systemctl --root="$root" mask serial-getty@ttyS0.service getty@tty1.service apt-daily.timer apt-daily-upgrade.timer \
    e2scrub_reap.service systemd-timesyncd.service >/dev/null 2>&1
# --- end of recipe
  cp "$root"/boot/vmlinuz-* "$cache/vmlinuz"
  cp "$root"/boot/initrd.img-* "$cache/initrd.img"
  rm -f "$cache/root.img"
  mke2fs -q -t ext4 -L ivpf-root -d "$root" "$cache/root.img" 3G >/dev/null || fail "mke2fs of the image"
  rm -rf "$root"
  echo "$recipe" > "$cache/recipe"
  echo "booted_runner: image made in $(elapsed "$t0") s"
fi

# --- the run's disks ---------------------------------------------------------------------------
t_disks=$(date +%s.%N)
payload=$(mktemp -d)
trap 'rm -rf "$payload"' EXIT
mkdir -p "$payload/lib"
cp "$here/guest.sh" "$deb" "$scenario" "$payload/"
cp "$sim" "$payload/ivpf-sim"
strip --strip-debug "$payload/ivpf-sim" 2>/dev/null || true
# Its shared libraries but the C and C++ runtime, which the guest has (the same Debian 12 ones).
for lib in $( (ldd "$sim" 2>/dev/null || true) | awk '$2 == "=>" && $3 ~ /^\// {print $3}'); do
  case "$(basename "$lib")" in libc.so*|libm.so*|libstdc++.so*|libgcc_s.so*|ld-linux*|libpthread*|libdl.so*|librt.so*) continue ;; esac
  cp -L "$lib" "$payload/lib/"
done
echo "IVPF_TIME_SCALE=${IVPF_SYSTEMD_TIME_SCALE:-10}" > "$payload/settings"
echo "IVPF_TRIES=${IVPF_SYSTEMD_TRIES:-1}" >> "$payload/settings"
rm -f "$cache/payload.img" "$cache/run.qcow2"
mke2fs -q -t ext4 -L ivpf-test -d "$payload" "$cache/payload.img" 512M >/dev/null
qemu-img create -q -f qcow2 -b "$cache/root.img" -F raw "$cache/run.qcow2"
echo "booted_runner: disks ready in $(elapsed "$t_disks") s"

# --- one boot (and the reboot the sequence asks for) ---------------------------------------------
# Besides the vcan: one real CAN controller on a qemu CAN bus of its own (qemu's SJA1000 model,
# the Kvaser PCIcan), so that the bit rate ivpf-can@ sets is read back over rtnetlink by ivpf-fw
# under its unit (the bit-rate refusal of guest.sh). No other node is on that bus.
out="$cache/console.log"
t_boot=$(date +%s.%N)
vm_nice=()
[ "$(id -u)" = 0 ] && vm_nice=(nice -n "${IVPF_VM_NICE:--10}")  # as the vcan VM (tests/can/vcan_runner.sh)
"${vm_nice[@]}" timeout "${IVPF_VM_TIMEOUT:-1500}" qemu-system-x86_64 -m 1536 -smp 2 -nographic \
  -kernel "$cache/vmlinuz" -initrd "$cache/initrd.img" \
  -append "root=/dev/vda rw console=ttyS0 quiet loglevel=3 systemd.show_status=0 panic=-1 no_timer_check" \
  -object can-bus,id=ivpfcan -device kvaser_pci,canbus=ivpfcan \
  -drive file="$cache/run.qcow2",if=virtio,format=qcow2 -drive file="$cache/payload.img",if=virtio,format=raw,readonly=on \
  </dev/null 2>&1 | tee "$out" | sed -e 's/\x1b\[[0-9;?]*[a-zA-Z]//g' -e 's/\x1bc//g' | grep -v -e '^\s*$' -e SeaBIOS -e iPXE -e 'Booting from' || true
rc=$(sed -n 's/.*IVPF_VM_EXIT=\([0-9]*\).*/\1/p' "$out" | tail -1)
[ -n "$rc" ] || { echo "booted_runner: the guest did not report an exit status (see $out)" >&2; rc=1; }
echo "booted_runner: finished with exit status $rc in $(elapsed "$t_start") s (VM $(elapsed "$t_boot") s, $(grep -c 'ivpf-test: boot' "$out") boots)"
exit "$rc"

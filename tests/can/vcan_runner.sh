#!/usr/bin/env bash
# Runs test binaries against a real vcan0 and returns their exit status.
#
#   vcan_runner.sh [--cache DIR] [--golden DIR] [--mode auto|native|vm] [--extra FILE]... -- BINARY [BINARY ...]
#
# native: where the kernel has SocketCAN (vcan0 exists, or `ip link add dev vcan0 type vcan` works).
# vm:     otherwise (this project's CI): boots Debian's kernel (the package linux-image-amd64 depends
#         on, fetched with apt-get download and unpacked with dpkg -x) under qemu with a busybox
#         initramfs, loads can.ko can-raw.ko can-dev.ko vcan.ko, brings vcan0 up and runs the same
#         binaries there, with their shared libraries copied in. Kernel, modules and the base
#         initramfs are cached in DIR (default build/vcan-vm); the binaries go into a second cpio
#         archive appended per run. See docs/can.md. --extra FILE: also copied into the VM's /tests
#         (debug info stripped, shared libraries included) without being run, e.g. the programs and
#         data a test script starts (tests/firmware/e2e_vcan.sh).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
cache="$here/../../build/vcan-vm"
golden="$here/golden"
mode=${IVPF_VCAN_MODE:-auto}
extras=()
while [ $# -gt 0 ]; do
  case "$1" in
    --cache) cache=$2; shift 2 ;;
    --golden) golden=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --extra) extras+=("$2"); shift 2 ;;
    --) shift; break ;;
    *) echo "vcan_runner: unknown option $1" >&2; exit 2 ;;
  esac
done
[ $# -gt 0 ] || { echo "vcan_runner: no test binaries given" >&2; exit 2; }
bins=("$@")
t_start=$(date +%s.%N)

elapsed() { awk -v a="$t_start" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}'; }

native_ok() {
  if ip link show vcan0 >/dev/null 2>&1; then return 0; fi
  [ "$(id -u)" -eq 0 ] || return 1
  modprobe vcan 2>/dev/null || true
  ip link add dev vcan0 type vcan 2>/dev/null || return 1
  ip link set vcan0 up
}

run_native() {
  echo "vcan_runner: mode=native (kernel $(uname -r) has SocketCAN)"
  ip link set vcan0 up 2>/dev/null || true
  local rc=0
  for b in "${bins[@]}"; do
    IVPF_GOLDEN_DIR="$golden" "$b" || rc=$?
  done
  echo "vcan_runner: mode=native finished with exit status $rc in $(elapsed) s"
  return $rc
}

fetch_kernel() {
  mkdir -p "$cache"
  if [ -f "$cache/vmlinuz" ] && [ -f "$cache/modules/vcan.ko" ]; then return 0; fi
  echo "vcan_runner: fetching the Debian kernel into $cache (first run only)"
  local pkg
  pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
  if [ -z "$pkg" ]; then
    apt-get update -qq
    pkg=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
  fi
  [ -n "$pkg" ] || { echo "vcan_runner: cannot resolve linux-image-amd64's kernel package" >&2; return 1; }
  local tmp
  tmp=$(mktemp -d)
  (cd "$tmp" && apt-get download "$pkg" >/dev/null 2>&1) || { echo "vcan_runner: apt-get download $pkg failed" >&2; rm -rf "$tmp"; return 1; }
  dpkg -x "$tmp"/*.deb "$tmp/x"
  mkdir -p "$cache/modules"
  cp "$tmp"/x/boot/vmlinuz-* "$cache/vmlinuz"
  local m
  for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
    local f
    f=$(find "$tmp"/x/lib/modules -path "*/kernel/$m*" | head -1)
    [ -n "$f" ] || { echo "vcan_runner: $m missing from $pkg" >&2; rm -rf "$tmp"; return 1; }
    case "$f" in
      *.xz) xz -dc "$f" > "$cache/modules/$(basename "$m")" ;;
      *.zst) zstd -qdc "$f" > "$cache/modules/$(basename "$m")" ;;
      *) cp "$f" "$cache/modules/$(basename "$m")" ;;
    esac
  done
  echo "$pkg" > "$cache/kernel-package"
  rm -rf "$tmp"
  rm -f "$cache/base.cpio.gz"
}

build_base() {
  [ -f "$cache/base.cpio.gz" ] && return 0
  local root
  root=$(mktemp -d)
  mkdir -p "$root"/{bin,sbin,proc,sys,dev,tmp,mods,tests,golden}
  cp "$(command -v busybox)" "$root/bin/busybox"
  cp "$cache"/modules/*.ko "$root/mods/"
  cat > "$root/init" <<'INIT'
#!/bin/busybox sh
/bin/busybox --install -s /bin
mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev; mount -t tmpfs tmp /tmp
for m in can can-raw can-dev vcan; do insmod /mods/$m.ko || echo "vcan-vm: insmod $m failed"; done
ip link set lo up
rc=1
if ip link add dev vcan0 type vcan && ip link set vcan0 up; then
  rc=0
  for t in $(cat /tests/list); do
    echo "vcan-vm: running $t"
    IVPF_GOLDEN_DIR=/golden /tests/$t -v 2>&1 || rc=$?
  done
else
  echo "vcan-vm: could not create vcan0"
fi
echo "IVPF_VM_EXIT=$rc"
poweroff -f
INIT
  chmod +x "$root/init"
  (cd "$root" && find . | cpio -o -H newc 2>/dev/null | gzip -1) > "$cache/base.cpio.gz"
  rm -rf "$root"
}

# The accelerator: IVPF_VM_ACCEL=kvm|tcg, or auto (default): KVM when /dev/kvm is writable and a
# bare kernel actually boots under it. Some nested hosts expose a /dev/kvm on which the guest
# hangs before its first message (seen here: kvm-pvm, stuck after "Probing EDD"); the probe boots
# the kernel without an initrd under KVM for up to 20 s and wants its panic message. The answer
# is cached per host boot (/proc/sys/kernel/random/boot_id).
vm_accel() {
  local want=${IVPF_VM_ACCEL:-auto}
  if [ "$want" != auto ]; then echo "$want"; return; fi
  [ -w /dev/kvm ] || { echo tcg; return; }
  local boot probe="$cache/kvm-probe"
  boot=$(cat /proc/sys/kernel/random/boot_id 2>/dev/null || echo unknown)
  if [ -f "$probe" ] && [ "$(head -1 "$probe")" = "$boot" ]; then sed -n 2p "$probe"; return; fi
  local answer=tcg
  if timeout 20 qemu-system-x86_64 -enable-kvm -cpu host -m 256 -nographic -no-reboot \
       -kernel "$cache/vmlinuz" -append "console=ttyS0 panic=-1" </dev/null 2>&1 |
     grep -q -e 'Kernel panic' -e 'Linux version'; then
    answer=kvm
  fi
  printf '%s\n%s\n' "$boot" "$answer" > "$probe"
  echo "vcan_runner: KVM probe: $answer" >&2
  echo "$answer"
}

run_vm() {
  echo "vcan_runner: mode=vm (kernel $(uname -r) has no SocketCAN: booting Debian's kernel under qemu)"
  command -v qemu-system-x86_64 >/dev/null || { echo "vcan_runner: qemu-system-x86_64 missing (scripts/install-deps --vm)" >&2; return 1; }
  fetch_kernel
  build_base
  local root
  root=$(mktemp -d)
  mkdir -p "$root/tests" "$root/golden"
  : > "$root/tests/list"
  local b lib
  for b in "${bins[@]}" "${extras[@]}"; do
    cp "$b" "$root/tests/"
    local listed=0 x
    for x in "${bins[@]}"; do if [ "$x" = "$b" ]; then listed=1; fi; done
    if [ "$listed" = 1 ]; then
      basename "$b" >> "$root/tests/list"
    else
      strip --strip-debug "$root/tests/$(basename "$b")" 2>/dev/null || true
    fi
    # shared libraries (and the dynamic loader) at their host paths
    for lib in $( (ldd "$b" 2>/dev/null || true) | awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}'); do
      mkdir -p "$root$(dirname "$lib")"
      cp -L "$lib" "$root$lib"
    done
  done
  cp "$golden"/*.log "$root/golden/" 2>/dev/null || true
  (cd "$root" && find . | cpio -o -H newc 2>/dev/null | gzip -1) > "$cache/tests.cpio.gz"
  rm -rf "$root"
  cat "$cache/base.cpio.gz" "$cache/tests.cpio.gz" > "$cache/initrd.gz"
  local accel=()
  case "$(vm_accel)" in
    kvm) accel=(-enable-kvm -cpu host) ;;
  esac
  # no_timer_check: a TCG guest on a loaded host can miss the kernel's IO-APIC timer check at boot
  # ("IO-APIC + timer doesn't work!", a panic before anything ran); the emulated timer is fine.
  # As root (CI), the VM runs at nice -10: beside CPU hogs at nice 0 (a loaded CI machine,
  # `stress-ng --cpu 6` on 2 cores) its vCPU threads still get most of the CPU and short waits,
  # which TCG turns into the guest's own timing; what is left of the host's stalls the tests
  # measure in the guest (tests/firmware/app/e2e_vcan.sh). IVPF_VM_NICE overrides the value.
  local vm_nice=()
  [ "$(id -u)" = 0 ] && vm_nice=(nice -n "${IVPF_VM_NICE:--10}")
  local out="$cache/console.log"
  local t_boot
  t_boot=$(date +%s.%N)
  "${vm_nice[@]}" timeout "${IVPF_VM_TIMEOUT:-280}" qemu-system-x86_64 "${accel[@]}" -m 512 -smp 2 -nographic -no-reboot \
    -kernel "$cache/vmlinuz" -initrd "$cache/initrd.gz" \
    -append "console=ttyS0 panic=-1 quiet loglevel=3 no_timer_check" </dev/null 2>&1 | tee "$out" | grep -v -e '^\s*$' -e 'SeaBIOS' -e 'iPXE' -e 'Booting from' -e 'Press Ctrl-B' | sed -e 's/\x1b\[[0-9;?]*[a-zA-Z]//g' -e 's/\x1bc//g' || true
  local rc
  rc=$(sed -n 's/.*IVPF_VM_EXIT=\([0-9]*\).*/\1/p' "$out" | tail -1)
  if [ -z "$rc" ]; then
    echo "vcan_runner: the VM did not report an exit status (see $out)" >&2
    rc=1
  fi
  echo "vcan_runner: mode=vm finished with exit status $rc in $(elapsed) s (VM $(awk -v a="$t_boot" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}') s, kernel $(cat "$cache/kernel-package" 2>/dev/null), accel ${accel[0]:-tcg})"
  return "$rc"
}

case "$mode" in
  native) native_ok || { echo "vcan_runner: no native vcan0" >&2; exit 1; }; run_native ;;
  vm) run_vm ;;
  auto) if native_ok; then run_native; else run_vm; fi ;;
  *) echo "vcan_runner: unknown mode $mode" >&2; exit 2 ;;
esac

#!/bin/bash
# The booted-system test's sequence, run by ivpf-test.service inside the Debian 12 guest of
# booted_runner.sh (systemd as PID 1, vcan can0, no network). Phase 1 (first boot): install with
# apt, the stand-ins as services, enable --now to READY, kill -9, SIGSTOP (watchdog kill), stop then
# start, USR2 / USR1, stand-ins killed (latched stop, no restart), systemctl restart, reboot.
# Then a can.conf bit rate that is not the bus file's, on the guest's real CAN controller (qemu's
# Kvaser PCIcan), refused under the installed unit. Phase 2 (after the reboot): running by itself,
# remove, purge. Each check prints one line; the
# last line is IVPF_VM_EXIT=<number of failed checks, 0 = passed>.
# Times are wall seconds from /proc/uptime and, over the time scale, scene seconds.
set -u
here=/mnt/ivpf-test
state=/var/lib/ivpf-test
. "$here/settings"
scale=$IVPF_TIME_SCALE
tries=$IVPF_TRIES
phase=$(cat "$state/phase" 2>/dev/null || echo 1)
failures=$(cat "$state/failures" 2>/dev/null || echo 0)
# The boot's jobs done (this unit is Type=exec: it does not hold the boot up).
systemctl is-system-running --wait >/dev/null 2>&1
echo "ivpf-test: boot, phase $phase ($(uname -r), $(systemctl --version | head -1), time scale $scale, system $(systemctl is-system-running), $(awk '{print $1}' /proc/uptime) s after boot)"
now() { awk '{print $1}' /proc/uptime; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN{printf "%.1f", b - a}'; }
ok() { echo "ivpf-test: ok: $*"; }
bad() { echo "ivpf-test: FAIL: $*"; failures=$((failures + 1)); echo "$failures" > "$state/failures"; }
finish() {
  echo "ivpf-test: $failures failed checks"
  journalctl -b -u ivpf-fw -u ivpf-can@can0 --no-pager -o short-monotonic | tail -60
  echo "IVPF_VM_EXIT=$failures"
  sync
  systemctl poweroff 2>/dev/null
  exit 0
}
mainpid() { systemctl show -p MainPID --value ivpf-fw; }
status_text() { systemctl show -p StatusText --value ivpf-fw; }
# Waits up to $2 wall seconds for `$1` (a command) to succeed; true when it did.
wait_for() {
  local t0
  t0=$(now)
  while ! eval "$1" >/dev/null 2>&1; do
    if awk -v a="$t0" -v b="$(now)" -v l="$2" 'BEGIN{exit !(b - a > l)}'; then return 1; fi
    sleep 0.2
  done
}
running() { [ "$(systemctl is-active ivpf-fw)" = active ] && [ "$(status_text)" = running ]; }
# The target of the issue: running again within 5 s of scene time at time_scale 1, here its scaled
# equivalent (plus RestartSec and WatchdogSec, which systemd waits in wall time) is the bound of
# every wait.
bound=$(awk -v s="$scale" 'BEGIN{printf "%d", 5 * s + 2 + 10}')
# What a restart takes, split at the journal's monotonic stamps (the clock of /proc/uptime) from
# t0, the kill or the command: notice = until systemd logs the main process's end ("Main process
# exited", or "Deactivated successfully" after a clean stop; a watchdog kill:
# its detection, up to WatchdogSec, and the SIGABRT), wait = until it logs "Starting" the unit again
# (RestartSec after a crash or a watchdog kill), exec = until the new process's first line (exec,
# reading the configuration, bus file and EDS, building the model: CPU work, as slow as the guest
# is), bring-up = until its "running:" line (the drives' bring-up over the bus: scene time, `scale`
# times longer in wall time here).
#   at time_scale 1 = notice + wait + exec + bring-up / scale
# counts the guest's slow CPU work whole (exec, and the kill's own part of notice): an upper bound
# for a native machine, printed. The check (under 5 s) takes exec as slow as the scene, exec / scale
# too: TCG runs the guest's CPU work about `scale` times slower, which is why the scale is 10, and
# counted whole it failed one watchdog restart of 40 (exec 2.9 s of guest CPU beside another VM).
restart_split() {  # $1 new pid, $2 t0; prints "notice wait exec bringup_wall upper checked" (seconds)
  { journalctl -b -u ivpf-fw -o short-monotonic --no-pager 2>/dev/null | sed 's/^/U /'
    journalctl -b "_PID=$1" -o short-monotonic --no-pager 2>/dev/null | sed 's/^/P /'; } |
    awk -v t0="$2" -v s="$scale" '
      { src = $1; $1 = ""; line = $0; gsub(/^ *\[ */, "", line); t = line + 0 }
      src == "U" && t >= t0 && te == "" && /Main process exited|Deactivated successfully|Failed with result/ { te = t }
      src == "U" && t >= t0 && ts == "" && /Starting ivpf-fw/ { ts = t }
      src == "P" && tf == "" { tf = t }
      src == "P" && tr == "" && /ivpf-fw: running:/ { tr = t }
      END {
        if (te == "" || ts == "" || tf == "" || tr == "") { print "? ? ? ? ? ?"; exit }
        printf "%.2f %.2f %.2f %.2f %.2f %.2f\n", te - t0, ts - te, tf - ts, tr - tf, (tf - t0) + (tr - tf) / s,
               (ts - t0) + (tf - ts) / s + (tr - tf) / s
      }'
}
# Running again with a main PID other than $1: prints the time taken, and records it (kind, wall,
# systemd's part, the start-up's wall, the time_scale-1 equivalent) in $state/restarts.
back_again() {  # $1 old pid, $2 what happened, $3 t0, $4 kind (for the summary)
  local t0=$3
  if wait_for "running && [ \"\$(mainpid)\" != $1 ] && [ \"\$(mainpid)\" != 0 ]" "$bound"; then
    local wall split
    wall=$(since "$t0")
    split=$(restart_split "$(mainpid)" "$t0")
    set -- "$@" $split
    ok "$2: running again (pid $(mainpid)) after $wall s wall (notice $5, wait $6, exec $7, bring-up $8 s wall = $(awk -v d="$8" -v s="$scale" 'BEGIN{printf "%.2f", d / s}') s scene): at time_scale 1 $9 s (exec counted whole), ${10} s (exec scaled)"
    [ -n "${4:-}" ] && echo "$4 $wall $5 $6 $7 $8 $9 ${10}" >> "$state/restarts"
    if [ -n "${4:-}" ] && awk -v e="${10}" 'BEGIN{exit !(e == "?" || e > 5)}'; then
      bad "$2: ${10} s at time_scale 1, the target is under 5 s"
    fi
  else
    bad "$2: not running again within $bound s (state $(systemctl is-active ivpf-fw), status '$(status_text)')"
    [ -n "${4:-}" ] && echo "$4 - - - - - - -" >> "$state/restarts"
  fi
}
# Per kind: how many of the tries came back, wall time and the time_scale-1 equivalent (min,
# median, max).
restart_summary() {
  local k
  for k in kill-9 watchdog stop-start restart; do
    awk -v k="$k" -v n="$tries" '
      $1 == k { all++; if ($2 != "-") { ok++; w[ok] = $2 + 0; e[ok] = $7 + 0; c[ok] = $8 + 0; nt[ok] = $3 + 0; wt[ok] = $4 + 0; ex[ok] = $5 + 0; br[ok] = $6 + 0 } }
      function sort(a, m,   i, j, t) { for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t } }
      function med(a, m) { return m % 2 ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2 }
      END {
        if (ok == 0) { printf "ivpf-test: restarts: %s: 0 of %d running again\n", k, all; exit }
        sort(w, ok); sort(e, ok); sort(c, ok); sort(nt, ok); sort(wt, ok); sort(ex, ok); sort(br, ok)
        printf "ivpf-test: restarts: %s: %d of %d running again; wall s min %.1f median %.1f max %.1f; at time_scale 1 (exec whole) s min %.2f median %.2f max %.2f, (exec scaled) max %.2f (medians: notice %.2f, wait %.2f, exec %.2f, bring-up %.2f wall)\n",
               k, ok, all, w[1], med(w, ok), w[ok], e[1], med(e, ok), e[ok], c[ok], med(nt, ok), med(wt, ok), med(ex, ok), med(br, ok)
      }' "$state/restarts"
  done
}

if [ "$phase" = 1 ]; then
  # --- install with apt (offline: every dependency is in the image) ---
  cd "$here" || exit 1
  t0=$(now)
  if apt-get install -y -q --no-install-recommends ./ivpf-fw_*.deb >/tmp/apt.log 2>&1; then
    ok "apt install ./$(basename "$here"/ivpf-fw_*.deb) in $(since "$t0") s"
  else
    bad "apt install"; cat /tmp/apt.log; finish
  fi
  id ivpf >/dev/null 2>&1 && ok "user ivpf exists" || bad "no user ivpf"
  # The cell: the vcan can0, the scenario's target, scaled time, the VM's overrun tolerance.
  scen=$(ls "$here"/*.yaml | head -1)
  sed -i -e "s/^duration_s:.*/duration_s: 0/" /etc/ivpf/ivpf-fw.yaml
  printf 'time_scale: %s\n' "$scale" >> /etc/ivpf/ivpf-fw.yaml
  mkdir -p /opt/ivpf-test
  cp "$here/ivpf-sim" "$scen" /opt/ivpf-test/
  cp -r "$here/lib" /opt/ivpf-test/
  # The watchdogs' tolerances from the guest's own lateness, as tests/firmware/app/e2e_vcan.sh.
  period_us=$((4000 * scale))
  probe=$(LD_LIBRARY_PATH=/opt/ivpf-test/lib /opt/ivpf-test/ivpf-sim lateness --period-ms $((period_us / 1000)) --seconds 5)
  late_max=$(echo "$probe" | sed -n 's/.* max \([0-9]*\) us.*/\1/p')
  n=$(awk -v l="${late_max:-0}" -v p="$period_us" 'BEGIN{n = int((2 * l + p - 1) / p) + 1; if (n > 100) n = 100; print n}')
  # The floors are e2e_vcan.sh's in the VM: 6 missed cycles (240 ms of wall time at time_scale 10;
  # 3, the firmware's own, tripped twice in 40 restarts here beside a build on the host).
  missing=6; overruns=6; gap=12
  [ "$n" -gt "$missing" ] && missing=$n
  [ "$n" -gt "$overruns" ] && overruns=$n
  [ "$n" -gt "$gap" ] && gap=$n
  ok "guest $probe: feedback missing $missing cycles, $overruns overruns in a row, gap $gap periods"
  sed -i -e "s/^watchdog:.*/watchdog: {require_sensor: true, overrun_max_gap_periods: $gap, overrun_fault_cycles: $overruns, feedback_missing_cycles: $missing}/" \
         -e '/^  require_sensor:/d' /etc/ivpf/ivpf-fw.yaml
  for s in drives sensor; do
    cat > /etc/systemd/system/ivpf-test-$s.service <<UNIT
[Unit]
Description=the $s stand-in of the booted-system test
After=ivpf-can@can0.service
Requires=ivpf-can@can0.service
Before=ivpf-fw.service
[Service]
Environment=LD_LIBRARY_PATH=/opt/ivpf-test/lib
ExecStart=/opt/ivpf-test/ivpf-sim e2e-$s /opt/ivpf-test/$(basename "$scen") --can can0 --time-scale $scale
[Install]
WantedBy=multi-user.target
UNIT
  done
  systemctl daemon-reload
  systemctl enable --now ivpf-test-drives ivpf-test-sensor >/dev/null 2>&1 || bad "stand-ins did not start"
  systemctl is-active ivpf-can@can0 >/dev/null && ok "ivpf-can@can0 active on a vcan: $(journalctl -b -u ivpf-can@can0 -o cat | grep -m1 'without bit timing')" \
    || bad "ivpf-can@can0 not active: $(systemctl status ivpf-can@can0 --no-pager | tail -5)"

  # --- enable --now: returns at READY=1 (Type=notify) ---
  t0=$(now)
  if systemctl enable --now ivpf-fw >/dev/null 2>&1 && running; then
    ok "enable --now: READY and running after $(since "$t0") s"
  else
    bad "enable --now: state $(systemctl is-active ivpf-fw), status '$(status_text)'"
  fi
  journalctl -b -u ivpf-fw -o cat | grep -q 'bit rate not checked' && bad "the sandbox blocked the bit-rate check: $(journalctl -b -u ivpf-fw -o cat | grep -m1 'bit rate not checked')"
  journalctl -b -u ivpf-fw -o cat | grep -q 'has no bit timing: bit rate check skipped' && ok "bit rate read over netlink under the unit's sandbox (vcan: nothing to compare)"
  caps=$(grep CapEff "/proc/$(mainpid)/status" | awk '{print $2}')
  [ "$caps" = 0000000000804000 ] && ok "CapEff $caps (CAP_SYS_NICE + CAP_IPC_LOCK)" || bad "CapEff $caps"

  for i in $(seq "$tries"); do
    # Four starts per round and one after it: StartLimitBurst=5 in 10 minutes refuses a sixth
    # start (on the arm too, until an operator's reset-failed), so each round begins with it.
    systemctl reset-failed ivpf-fw
    # --- crash --- (0.3 s of scene time after running: the drives' heartbeat consumer watches
    # from the first master heartbeat after their configuration, one every 50 ms)
    sleep "$(awk -v s="$scale" 'BEGIN{print 0.3 * s}')"
    pid=$(mainpid); t0=$(now)
    kill -9 "$pid"
    back_again "$pid" "kill -9 ($i/$tries)" "$t0" kill-9
    # The new process found all six in Fault by the loss of the old one's heartbeat, and reset them.
    # (the journal may lag behind the status the service manager already has: up to 10 s)
    resets() { journalctl -b "_PID=$(mainpid)" -o cat | grep -c 'in Fault at start-up: 0x8130 (heartbeat or life guard error): reset'; }
    wait_for '[ "$(resets)" = 6 ]' 10
    n=$(resets)
    [ "$n" = 6 ] && ok "kill -9: the restart reset the six drives' 0x8130" ||
      bad "kill -9: the new process reset $n drives' 0x8130, want 6"
    # --- hung process: the service watchdog kills it ---
    pid=$(mainpid); t0=$(now)
    kill -STOP "$pid"
    back_again "$pid" "SIGSTOP, watchdog kill ($i/$tries)" "$t0" watchdog
    # --- stop, then start ---
    pid=$(mainpid); t0=$(now)
    systemctl stop ivpf-fw
    [ "$(systemctl is-active ivpf-fw)" = inactive ] && ok "stop: inactive" || bad "stop: $(systemctl is-active ivpf-fw)"
    systemctl start ivpf-fw
    back_again "$pid" "stop then start ($i/$tries)" "$t0" stop-start
    # --- systemctl restart ---
    pid=$(mainpid); t0=$(now)
    systemctl restart ivpf-fw
    back_again "$pid" "systemctl restart ($i/$tries)" "$t0" restart
  done
  wd=$(journalctl -b -u ivpf-fw -o cat | grep -m1 'Watchdog timeout')
  [ -n "$wd" ] && ok "the service watchdog fired: $wd" || bad "no 'Watchdog timeout' in the journal after SIGSTOP"
  restart_summary

  # --- a can.conf bit rate that is not the bus file's: refused under the installed unit ---
  # The guest's real CAN controller (qemu's Kvaser PCIcan, kvaser_pci: bit timing, unlike the vcan)
  # as the documented second interface (docs/deploy.md: `can:` in ivpf-fw.yaml and a drop-in
  # naming ivpf-can@IFACE), its /etc/ivpf/can-IFACE.conf at 500 kbit/s while bus.yml says 1 Mbit/s:
  # ivpf-can@ sets it, ivpf-fw reads it over rtnetlink inside its own sandbox and refuses (exit 1).
  # Then at 1 Mbit/s the same check passes (the start then fails for want of drives on that bus).
  modprobe kvaser_pci 2>/dev/null
  hw=
  for d in /sys/class/net/*; do
    [ "$(basename "$(readlink -f "$d/device/driver" 2>/dev/null)")" = kvaser_pci ] && hw=$(basename "$d")
  done
  if [ -z "$hw" ]; then
    bad "no CAN controller in the guest (qemu's kvaser_pci): the bit-rate refusal is not tested"
  else
    systemctl stop ivpf-fw
    cp /etc/ivpf/ivpf-fw.yaml "$state/ivpf-fw.yaml"
    sed -i -e "s/^can:.*/can: $hw/" /etc/ivpf/ivpf-fw.yaml
    mkdir -p /run/systemd/system/ivpf-fw.service.d
    printf '[Unit]\nRequires=\nAfter=\nRequires=ivpf-can@%s.service\nAfter=ivpf-can@%s.service\n' "$hw" "$hw" \
      > /run/systemd/system/ivpf-fw.service.d/ivpf-test-bitrate.conf
    echo "IVPF_CAN_BITRATE=500000" > "/etc/ivpf/can-$hw.conf"
    systemctl daemon-reload
    systemctl reset-failed ivpf-fw
    systemctl start ivpf-fw 2>/dev/null && bad "bit rate 500000 on $hw: the start did not fail"
    rate=$(ip -details link show "$hw" | sed -n 's/.*bitrate \([0-9]*\).*/\1/p' | head -1)
    line=$(journalctl -b -u ivpf-fw -o cat | grep 'CAN bitrate mismatch' | tail -1)
    # The exit status from the journal (ExecMainStatus is the next start's once the restart runs).
    st=$(journalctl -b -u ivpf-fw -o cat | grep 'Main process exited, code=exited, status=' | tail -1 | sed -n 's/.*status=\([0-9]*\).*/\1/p')
    if [ "$rate" = 500000 ] && [ "$st" = 1 ] &&
       echo "$line" | grep -q "CAN bitrate mismatch: $hw runs at 500000 bit/s, the bus configuration says 1000000 bit/s (/etc/ivpf/bus.yml: master.bitrate)"; then
      ok "can-$hw.conf at 500000 bit/s (ip: $rate): refused under the unit, exit $st: $line"
    else
      bad "bit rate mismatch on $hw not refused as documented (ip: ${rate:-none}, exit ${st:-?}): '${line}' $(journalctl -b -u ivpf-fw -o cat | tail -3)"
    fi
    systemctl stop ivpf-fw
    echo "IVPF_CAN_BITRATE=1000000" > "/etc/ivpf/can-$hw.conf"
    systemctl restart "ivpf-can@$hw"
    rate=$(ip -details link show "$hw" | sed -n 's/.*bitrate \([0-9]*\).*/\1/p' | head -1)
    systemctl reset-failed ivpf-fw
    systemctl start --no-block ivpf-fw
    wait_for "journalctl -b -u ivpf-fw -o cat | grep -q '$hw runs at [0-9]* bit/s (sample point'" "$bound"
    systemctl stop ivpf-fw
    line=$(journalctl -b -u ivpf-fw -o cat | grep "$hw runs at [0-9]* bit/s (sample point" | tail -1)
    echo "$line" | grep -q "$hw runs at 1000000 bit/s (sample point [0-9.]* %) as configured" &&
      ok "can-$hw.conf at 1000000 bit/s (ip: $rate): the check passes under the unit: $line" ||
      bad "bit rate 1000000 on $hw (ip: ${rate:-none}): no 'as configured' line ('$line')"
    rm -f /run/systemd/system/ivpf-fw.service.d/ivpf-test-bitrate.conf "/etc/ivpf/can-$hw.conf"
    cp "$state/ivpf-fw.yaml" /etc/ivpf/ivpf-fw.yaml
    systemctl daemon-reload
    systemctl stop "ivpf-can@$hw"
    systemctl reset-failed ivpf-fw
    t0=$(now)
    systemctl start ivpf-fw
    wait_for running "$bound" && ok "back on can0: running after $(since "$t0") s" || bad "back on can0: status '$(status_text)'"
  fi

  # --- operator stop and recover ---
  systemctl kill -s USR2 --kill-whom=main ivpf-fw
  wait_for 'status_text | grep -q "^STOPPED"' "$bound" &&
    ok "USR2: $(status_text)" || bad "USR2: status '$(status_text)'"
  systemctl kill -s USR1 --kill-whom=main ivpf-fw
  wait_for running "$bound" && ok "USR1: running" || bad "USR1: status '$(status_text)'"

  # --- stand-ins gone: a latched stop, no restart ---
  restarts=$(systemctl show -p NRestarts --value ivpf-fw); pid=$(mainpid)
  systemctl stop ivpf-test-drives ivpf-test-sensor
  wait_for 'status_text | grep -q "^STOPPED"' "$bound" && ok "stand-ins killed: $(status_text)" || bad "stand-ins killed: status '$(status_text)'"
  sleep 5
  [ "$(mainpid)" = "$pid" ] && [ "$(systemctl show -p NRestarts --value ivpf-fw)" = "$restarts" ] &&
    ok "latched stop: same process, no restart" || bad "a latched stop was restarted (pid $pid -> $(mainpid))"
  # An operator's stop of a stopped controller (exit 3) ends the unit cleanly.
  systemctl stop ivpf-fw
  result=$(systemctl show -p Result --value ivpf-fw)
  [ "$(systemctl is-failed ivpf-fw)" != failed ] && ok "stop in a latched stop: $(systemctl is-active ivpf-fw), result $result" ||
    bad "stop in a latched stop left the unit failed (result $result)"
  systemctl start ivpf-test-drives ivpf-test-sensor
  t0=$(now)
  systemctl restart ivpf-fw
  back_again "$pid" "systemctl restart after the stand-ins came back" "$t0" ""

  echo 2 > "$state/phase"
  echo "ivpf-test: rebooting"
  sync
  systemctl reboot 2>/dev/null
  exit 0
fi

# --- phase 2: after the reboot ---
if wait_for running "$bound"; then
  ok "after the reboot: running by itself (pid $(mainpid), $(journalctl -b -u ivpf-fw -o cat | grep -c 'running:') running line)"
else
  bad "after the reboot: state $(systemctl is-active ivpf-fw), status '$(status_text)'"
fi
systemctl stop ivpf-test-drives ivpf-test-sensor
echo "# changed" >> /etc/ivpf/ivpf-fw.yaml
if apt-get remove -y -q ivpf-fw >/tmp/apt.log 2>&1; then
  [ ! -e /usr/bin/ivpf-fw ] && [ ! -e /lib/systemd/system/ivpf-fw.service ] && [ -f /etc/ivpf/ivpf-fw.yaml ] &&
    ok "apt remove: binary and units gone, changed conffile kept" || bad "apt remove left: $(ls /usr/bin/ivpf-fw /lib/systemd/system/ivpf-* 2>&1)"
  [ "$(systemctl is-active ivpf-fw)" != active ] || bad "ivpf-fw still active after remove"
else
  bad "apt remove"; cat /tmp/apt.log
fi
if apt-get purge -y -q ivpf-fw >/tmp/apt.log 2>&1; then
  left=$(ls -d /etc/ivpf /var/lib/ivpf /usr/libexec/ivpf-fw /etc/systemd/system/multi-user.target.wants/ivpf-fw.service 2>/dev/null)
  if [ -z "$left" ] && ! id ivpf >/dev/null 2>&1 && ! dpkg -l ivpf-fw 2>/dev/null | grep -q '^[ir]'; then
    ok "apt purge: nothing left (configuration, state, user, links)"
  else
    bad "apt purge left: $left $(id ivpf 2>&1)"
  fi
else
  bad "apt purge"; cat /tmp/apt.log
fi
finish

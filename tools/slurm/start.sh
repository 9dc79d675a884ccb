#!/usr/bin/env bash
# Start a single-node SLURM on this machine (as root): install Debian's
# slurm-wlm and munge if missing, write /etc/slurm/slurm.conf for this host
# (its hostname, CPUs, memory from /proc/meminfo) from slurm.conf.in, then
# start munged, slurmctld and slurmd, and wait until the node takes jobs.
# tools/slurm/stop.sh stops them again. State and logs: $MSK_SLURM_STATE
# (default /var/lib/msk-slurm).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
STATE=${MSK_SLURM_STATE:-/var/lib/msk-slurm}
CONF=/etc/slurm/slurm.conf

if [ "$(id -u)" -ne 0 ]; then echo "start.sh: run as root" >&2; exit 1; fi

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  echo "start.sh: installing slurm-wlm and munge"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

host=$(hostname -s)
cpus=$(nproc)
# MemTotal in MiB, less 5 % so slurmd's own count is never below it.
memory=$(awk '/^MemTotal:/ {printf "%d", $2 / 1024 * 0.95}' /proc/meminfo)
mkdir -p /etc/slurm "$STATE/slurmctld" "$STATE/slurmd"
new=$(mktemp)
sed -e "s|@HOST@|$host|g" -e "s|@CPUS@|$cpus|g" -e "s|@MEMORY@|$memory|g" \
  -e "s|@STATE@|$STATE|g" "$HERE/slurm.conf.in" > "$new"
changed=yes
cmp -s "$new" "$CONF" && changed=no
mv "$new" "$CONF" && chmod 644 "$CONF"
echo "start.sh: $CONF for $host, CPUs=$cpus, RealMemory=$memory MiB"

# munge: a key (the package makes one; make one if not), then the daemon as
# the munge user.
if [ ! -s /etc/munge/munge.key ]; then
  mkdir -p /etc/munge
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
fi
chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
if ! munge -n </dev/null >/dev/null 2>&1; then
  runuser -u munge -- /usr/sbin/munged
fi

running() { [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }
# Daemons already up reread a changed slurm.conf.
if running "$STATE/slurmctld.pid"; then
  [ "$changed" = no ] || scontrol reconfigure
else
  slurmctld
fi
running "$STATE/slurmd.pid" || slurmd

# Wait for the node to be idle (it starts as unknown, or down after a
# restart with ReturnToService=2 it comes back by itself).
for _ in $(seq 60); do
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
  case "$state" in
    idle*|mixed*|allocated*) echo "start.sh: node $host $state"; exit 0 ;;
    down*|drain*) scontrol update nodename="$host" state=resume 2>/dev/null || true ;;
  esac
  sleep 1
done
echo "start.sh: node $host not up (state '${state:-none}'); see $STATE/*.log" >&2
exit 1

#!/usr/bin/env bash
# Stop what tools/slurm/start.sh started: slurmd, slurmctld, munged (by their
# pid files), leaving the packages and /etc/slurm/slurm.conf in place.
set -uo pipefail
STATE=${MSK_SLURM_STATE:-/var/lib/msk-slurm}

# A process that runs (an exited daemon no one reaps stays as a zombie).
alive() { [ -r "/proc/$1/stat" ] && [ "$(awk '{print $3}' "/proc/$1/stat")" != Z ]; }
stop() {  # name pidfile
  local pid
  pid=$(cat "$2" 2>/dev/null) || return 0
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    kill "$pid"
    for _ in $(seq 50); do alive "$pid" || break; sleep 0.2; done
    echo "stop.sh: stopped $1"
  fi
}
stop slurmd "$STATE/slurmd.pid"
stop slurmctld "$STATE/slurmctld.pid"
stop munged /run/munge/munged.pid

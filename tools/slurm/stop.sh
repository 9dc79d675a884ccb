#!/usr/bin/env bash
# Stop what tools/slurm/start.sh started: slurmd, slurmctld, munged (by their
# pid files), leaving the packages and /etc/slurm/slurm.conf in place.
set -uo pipefail
STATE=${MSK_SLURM_STATE:-/var/lib/msk-slurm}

stop() {  # name pidfile
  if [ -s "$2" ] && kill -0 "$(cat "$2")" 2>/dev/null; then
    kill "$(cat "$2")"
    for _ in $(seq 30); do kill -0 "$(cat "$2")" 2>/dev/null || break; sleep 0.2; done
    echo "stop.sh: stopped $1"
  fi
}
stop slurmd "$STATE/slurmd.pid"
stop slurmctld "$STATE/slurmctld.pid"
stop munged /run/munge/munged.pid

#!/usr/bin/env bash
# The job state Snakemake's cluster-generic executor asks for: given the id
# sbatch --parsable printed, print running, success or failed. scontrol
# knows running jobs and finished ones for MinJobAge (3600 s in
# tools/slurm/slurm.conf.in); squeue is asked when scontrol has no record.
set -uo pipefail
id=${1%%;*}
state=$(scontrol show job -o "$id" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
if [ -z "$state" ]; then
  state=$(squeue -h -j "$id" -o %T 2>/dev/null | head -1)
fi
case "$state" in
  COMPLETED) echo success ;;
  PENDING|CONFIGURING|RUNNING|COMPLETING|SUSPENDED|REQUEUED|REQUEUE_HOLD|REQUEUE_FED|RESIZING|SIGNALING|STAGE_OUT|STOPPED|RESV_DEL_HOLD)
    echo running ;;
  "") echo "status.sh: no record of job $id" >&2; echo failed ;;
  *) echo failed ;;
esac

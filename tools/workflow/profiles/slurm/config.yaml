# Snakemake profile: the workflow through SLURM (make workflow-slurm, or
# snakemake --profile tools/workflow/profiles/slurm ...).
#
# Executor: cluster-generic. Every job is one sbatch; its state comes from
# status.sh (scontrol, then squeue), so the cluster needs no accounting
# (slurmdbd). The `slurm` executor plugin reads states with sacct instead;
# see docs/workflow.md for why and for the settings to change on a real
# cluster (partition, account, memory, runtime, jobs, status interval).
executor: cluster-generic
cluster-generic-submit-cmd: >-
  mkdir -p .snakemake/slurm-logs/{rule} &&
  sbatch --parsable
  --partition={resources.slurm_partition}
  --cpus-per-task={threads}
  --mem={resources.mem_mb}
  --time={resources.runtime}
  --job-name=msk-{rule}
  --output=.snakemake/slurm-logs/{rule}/%j.log
cluster-generic-status-cmd: status.sh
cluster-generic-cancel-cmd: scancel
# Jobs queued at once (SLURM runs as many as the node's CPUs allow).
jobs: 8
default-resources:
  - slurm_partition=main
  - mem_mb=1000
  - runtime=30
# One node here: poll often. On a shared cluster 10 to 30 s is politer.
seconds-between-status-checks: 1
max-status-checks-per-second: 20
latency-wait: 10
printshellcmds: false

#!/usr/bin/env bash
# CI: scripts/slurm_campaign.sh on a real one-node Slurm cluster on this machine. Installs
# Debian's slurm-wlm and munge (apt-get, when missing), starts munged, slurmctld and slurmd by
# hand on localhost with a configuration in a temporary directory (no systemd, no cgroups:
# proctrack/linuxproc, task/none; its own munge socket and key and its own ports, so nothing of
# an existing installation is used or touched), runs a 5-episode, 2-variant campaign as 3
# array tasks plus the dependent merge job, checks that the merge's episodes.csv and steps.csv
# equal a single-machine run's in every column but the wall-clock ones, and stops the daemons.
#
# Usage: scripts/ci_slurm.sh [RISKPLAN_BINARY]   (default build/apps/riskplan)
# Needs root (apt-get, daemons). Exit status 0 when the results match, 1 otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."
source_dir=$(pwd)
riskplan=$(realpath "${1:-build/apps/riskplan}")
[ -x "$riskplan" ] || { echo "ci_slurm.sh: no riskplan binary at $riskplan" >&2; exit 1; }
started=$(date +%s)

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
  ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

work=$(mktemp -d /tmp/riskplan-ci-slurm.XXXXXX)
chmod 700 "$work"
stop_daemons() {
  local pid
  for pid_file in "$work"/slurmd.pid "$work"/slurmctld.pid "$work"/munged.pid; do
    [ -s "$pid_file" ] || continue
    pid=$(cat "$pid_file")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  done
}
on_exit() {
  local status=$?
  stop_daemons
  if [ "$status" -ne 0 ]; then
    echo "ci_slurm.sh: failed; the daemons' logs:" >&2
    for log in "$work"/*.log "$work"/out/logs/*.out; do
      [ -f "$log" ] && { echo "== $log" >&2; tail -n 20 "$log" >&2; }
    done
  fi
  rm -rf "$work"
  exit "$status"
}
trap on_exit EXIT

# munge: a key of its own, a socket of its own (slurm.conf's AuthInfo points at it).
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge.key"
munged --force --key-file="$work/munge.key" --socket="$work/munge.socket" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munged.seed"
for _ in $(seq 50); do [ -S "$work/munge.socket" ] && break; sleep 0.1; done

node=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work/state" "$work/spool"
cat >"$work/slurm.conf" <<EOF
ClusterName=riskplan-ci
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge.socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$work/slurm.conf
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do
  sinfo -h -o %t 2>/dev/null | grep -q idle && break
  sleep 0.2
done
sinfo -h -o %t | grep -q idle || { echo "ci_slurm.sh: the node did not come up" >&2; exit 1; }
echo "ci_slurm.sh: one-node Slurm up ($(sinfo -V)) after $(($(date +%s) - started)) s"

# The campaign of tests/eval/test_campaign_shards.cpp: 5 episodes x (cvar, oracle), ~1 s whole.
cat >"$work/base.yaml" <<'EOF'
name: tiny
seed: 3
world: {min: [0, 0], max: [8, 8], resolution: 0.1}
map:
  circles:
    - centre: [6.5, 1.5]
      radius: 0.5
robot: {type: point, spheres: [{radius: 0.2, offset: [0, 0]}]}
start: {position: [1, 1]}
goal: {position: [7, 7]}
duration: 8
hazard:
  sources:
    - centre: [4, 2.5]
gp: {signal_variance: 100, length_scale: 1.0}
risk: {metric: cvar, beta: 0.05, alpha: 30, gamma: 0.1}
planner:
  type: igpmp2
  igpmp2: {intervals: 12, interpolation_points: 3, max_iterations: 40}
EOF
cat >"$work/campaign.yaml" <<'EOF'
name: tiny_slurm
base_scenario: base.yaml
episodes: 5
seed: 5
start:
  position: {min: [0.5, 0.5], max: [1.5, 3.0]}
goal:
  position: {min: [6.5, 4.5], max: [7.5, 7.5]}
min_distance: 5
hazard:
  sources: {min: 1, max: 2}
  centre: {min: [3, 2], max: [5, 5]}
  gain: {min: 60, max: 120}
  width: {min: [0.8, 0.8], max: [1.2, 1.2]}
  near_line: 1.0
variants:
  - name: cvar
    planner: {type: igpmp2}
    risk: {enabled: true, metric: cvar}
  - name: oracle
    planner: {type: oracle}
EOF

submitted=$(RISKPLAN=$riskplan bash "$source_dir/scripts/slurm_campaign.sh" \
  "$work/campaign.yaml" "$work/out" 3)
echo "$submitted"
array_job=$(sed -n 's/^array job \([0-9]*\):.*/\1/p' <<<"$submitted")
merge_job=$(sed -n 's/^merge job \([0-9]*\):.*/\1/p' <<<"$submitted")
[ -n "$array_job" ] && [ -n "$merge_job" ] || { echo "ci_slurm.sh: no job ids printed" >&2; exit 1; }

# Meanwhile, the same campaign on this machine alone.
"$riskplan" campaign "$work/campaign.yaml" --out "$work/single" --threads 1 --no-plots --quiet

state=""
for _ in $(seq 600); do
  state=$(scontrol show job "$merge_job" -o 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
  case "$state" in
    COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | DEADLINE) break ;;
  esac
  sleep 0.5
done
[ "$state" = COMPLETED ] || { echo "ci_slurm.sh: merge job $merge_job ended $state" >&2; exit 1; }
for k in 0 1 2; do
  grep -q '"shard": "'$k'/3"' "$work/out/shard-$k/campaign.json" ||
    { echo "ci_slurm.sh: shard-$k does not record shard $k/3" >&2; exit 1; }
done

/usr/bin/python3 - "$work/single" "$work/out/merged" <<'EOF'
import csv, sys
timing = {"plan_time_median_ms", "plan_time_p95_ms", "plan_time_max_ms", "first_plan_ms",
          "wall_time_s", "planning_time_ms", "global_search_ms"}
single, merged = sys.argv[1], sys.argv[2]
def rows(path):
    with open(path, newline="") as f:
        return [{k: v for k, v in r.items() if k not in timing} for r in csv.DictReader(f)]
for name in ("episodes.csv", "steps.csv"):
    a, b = rows(f"{single}/{name}"), rows(f"{merged}/{name}")
    if a != b or not a:
        sys.exit(f"ci_slurm.sh: {name} of the Slurm merge differs from the single-machine run")
    print(f"ci_slurm.sh: {name}: {len(a)} rows, identical but the wall-clock columns")
for name in ("campaign.json", "campaign.yaml"):
    if open(f"{single}/{name}", "rb").read() != open(f"{merged}/{name}", "rb").read():
        sys.exit(f"ci_slurm.sh: {name} differs")
EOF
test -s "$work/out/merged/figures/exposure.png"
echo "ci_slurm.sh: Slurm shards + merge equal the single-machine run ($(($(date +%s) - started)) s)"

#!/bin/bash
# A real distributed bake with Slurm on this one machine: a one-node Slurm cluster on localhost runs
# an array of 3 bake tasks (scripts/slurm/bake_array.sbatch, each `aobake bake ... --shard I/3`) and
# then the assemble job (scripts/slurm/assemble.sbatch), and the demo checks that the farm's outputs
# equal a local one-process bake and assemble of the same kit:
#   - every map and PNG (.exr, .png) byte for byte (cmp), and the same set of files;
#   - the reports (NAME.bake.json) and the level's manifest.json equal except for timing members
#     (seconds, phases, raysPerSecond, and the manifest's *Seconds / *PerSecond, at any depth);
#   - each block baked by exactly one array task (from the per-task logs).
#
# Usage (as root, from the repository root, on Debian 12; no systemd needed, e.g. in a container):
#   scripts/slurm_demo.sh [AOBAKE_BINARY]       (default: build/cli/aobake)
#
# What it does to the machine: installs slurm-wlm and munge with apt-get when missing, creates a munge
# key when there is none, writes /etc/slurm/slurm.conf (a one-node cluster, partition "demo"; it
# refuses to replace a slurm.conf it did not write), starts munged (unless one runs), slurmctld and
# slurmd directly as daemons, and stops the daemons it started when it ends (also on failure or
# Ctrl-C), so it can be run again. Its files go to a fresh /tmp/aobake-slurm-demo.XXXXXX, removed on
# success unless KEEP_WORK=1 (kept on failure, with the job logs).
#
# Environment: SLURM_DEMO_TIMEOUT (seconds to wait for the jobs, default 600), KEEP_WORK=1.
#
# Time on the development machine (Debian 12 container under gVisor, 2 cores, Slurm 22.05.8), measured
# end to end with `time`: about 13 s when Slurm and munge are installed (local bake 0.6 s, local
# assemble 0.7 s, farm run about 4 s from submitting to both jobs done; the rest is starting and
# stopping munged, slurmctld and slurmd, about 3 s each way); about 26 s on a fresh machine, with the
# apt-get install of slurm-wlm and munge from a nearby Debian mirror.
set -euo pipefail

# ---- arguments and paths ------------------------------------------------------------------------
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [ $# -gt 1 ]; then
  sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//' >&2
  exit 2
fi
if [ $# -eq 1 ]; then
  # Resolve a relative path against the caller's directory before changing to the repository.
  case $1 in
    /*) aobake=$1 ;;
    *) aobake=$(cd "$(dirname "$1")" && pwd)/$(basename "$1") ;;
  esac
else
  aobake=build/cli/aobake
fi
cd "$repo"

shards=3
timeout_s=${SLURM_DEMO_TIMEOUT:-600}
# No -q: without it each array task's log names the blocks it baked (checked below). The local and the
# farm bakes get exactly the same arguments, so the command line recorded in the outputs is the same.
bake_options="--resolution 64 --samples 32 --grid 12 --distance 1.0"
conf=/etc/slurm/slurm.conf
marker="# Written by aobake scripts/slurm_demo.sh"
pid_dir=/run/slurm
# Its own state and spool folders: slurmctld refuses a StateSaveLocation of another ClusterName.
spool=/var/spool/slurm-aobake-demo
log_dir=/var/log/slurm

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }
say() { echo "slurm_demo: $*"; }
die() {
  echo "slurm_demo: FAILED: $*" >&2
  exit 1
}

t_start=$(now)
[ "$(id -u)" = 0 ] || die "run as root (it installs packages and starts the Slurm daemons)"
[ -x "$aobake" ] || die "no aobake binary at $aobake (build it, or pass its path)"

# ---- cleanup: stop what this script started -------------------------------------------------------
started_munged=""
started_slurmctld=""
started_slurmd=""
jobs_to_cancel=""
work=""
ok=0

term_pid() { # PID...: send SIGTERM to those that run
  local pid
  for pid in "$@"; do
    [ -n "$pid" ] && kill -0 "$pid" 2> /dev/null && kill "$pid" 2> /dev/null
  done
  return 0
}

wait_pid() { # NAME PID: wait up to 15 s for PID to exit, then SIGKILL it
  local name=$1 pid=$2 i
  [ -n "$pid" ] || return 0
  for i in $(seq 1 150); do
    kill -0 "$pid" 2> /dev/null || return 0
    sleep 0.1
  done
  echo "slurm_demo: $name ($pid) did not stop; killing it" >&2
  kill -9 "$pid" 2> /dev/null || true
}

stop_pid() { # NAME PID
  term_pid "$2"
  wait_pid "$1" "$2"
}

# active_jobs JOBID...: "ID STATE" of those of the jobs (and array tasks) not yet ended.
active_jobs() {
  local ids
  ids=$(tr ' ' ',' <<< "$*")
  squeue -h -t all -j "$ids" -o "%i %T" 2> /dev/null |
    grep -Ev ' (COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|PREEMPTED|BOOT_FAIL|DEADLINE)$' || true
}

cleanup() {
  local rc=$?
  set +e
  if [ -n "$jobs_to_cancel" ] && [ -n "$started_slurmctld" ]; then
    # Cancel our jobs and wait (up to 30 s) until they have left the node: a job step whose
    # slurmctld is gone would linger, retrying to report its end.
    # shellcheck disable=SC2086 # two job ids
    scancel $jobs_to_cancel 2> /dev/null
    for i in $(seq 1 60); do
      [ -z "$(active_jobs "$jobs_to_cancel")" ] && break
      sleep 0.5
    done
  fi
  # Both Slurm daemons at once (each takes a second or two), then munged, which they use.
  term_pid "$started_slurmd" "$started_slurmctld"
  wait_pid slurmd "$started_slurmd"
  wait_pid slurmctld "$started_slurmctld"
  stop_pid munged "$started_munged"
  if [ -n "$work" ]; then
    if [ "$ok" = 1 ] && [ "${KEEP_WORK:-0}" != 1 ]; then
      rm -rf "$work"
    else
      echo "slurm_demo: files kept in $work (job logs in $work/logs; daemon logs in $log_dir)" >&2
    fi
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# ---- install ----------------------------------------------------------------------------------------
need=()
for c in sbatch squeue scontrol slurmctld slurmd; do command -v "$c" > /dev/null || need=(slurm-wlm); done
command -v munged > /dev/null || need+=(munge)
[ -x /usr/bin/python3 ] || need+=(python3)
if [ "${#need[@]}" -gt 0 ]; then
  say "installing ${need[*]} (apt-get)"
  export DEBIAN_FRONTEND=noninteractive
  apt_log=$(mktemp /tmp/aobake-slurm-demo-apt.XXXXXX)
  { apt-get update -q && apt-get install -y -q --no-install-recommends "${need[@]}"; } > "$apt_log" 2>&1 || {
    tail -n 20 "$apt_log" >&2
    die "apt-get install ${need[*]} failed (log: $apt_log)"
  }
  rm -f "$apt_log"
fi
slurm_version=$(slurmctld -V | awk '{print $NF}')

# ---- munge --------------------------------------------------------------------------------------------
if [ ! -s /etc/munge/munge.key ]; then
  say "creating /etc/munge/munge.key"
  install -d -o munge -g munge -m 0700 /etc/munge
  if command -v mungekey > /dev/null; then
    mungekey --create --keyfile=/etc/munge/munge.key
  else
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
  fi
  chown munge:munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
fi
if munge -n 2> /dev/null | unmunge > /dev/null 2>&1; then
  say "munged is already running"
else
  install -d -o munge -g munge -m 0755 /run/munge
  install -d -o munge -g munge -m 0700 /var/log/munge /var/lib/munge
  rm -f /run/munge/munged.pid
  runuser -u munge -- munged || die "munged did not start (see /var/log/munge/munged.log)"
  for i in $(seq 1 50); do
    [ -s /run/munge/munged.pid ] && started_munged=$(cat /run/munge/munged.pid)
    [ -n "$started_munged" ] && munge -n 2> /dev/null | unmunge > /dev/null 2>&1 && break
    [ "$i" -lt 50 ] || die "munged does not answer (see /var/log/munge/munged.log)"
    sleep 0.1
  done
fi

# ---- slurm.conf -------------------------------------------------------------------------------------
node=$(hostname -s)
cpus=$(nproc)
if [ -e "$conf" ] && ! grep -qxF "$marker" "$conf"; then
  die "$conf exists and was not written by this demo: not replacing it (move it away to run the demo)"
fi
# A running Slurm with our configuration: left over from an interrupted run of this demo; stop it.
for d in slurmd slurmctld; do
  if [ -s "$pid_dir/$d.pid" ]; then
    pid=$(cat "$pid_dir/$d.pid")
    if [ "$(cat "/proc/$pid/comm" 2> /dev/null)" = "$d" ]; then
      say "stopping the $d ($pid) of an earlier run"
      stop_pid "$d" "$pid"
    fi
  fi
done

# Start from a clean state: no jobs or node states of an earlier run.
rm -rf "$spool"
mkdir -p /etc/slurm "$spool/slurmctld" "$spool/slurmd" "$pid_dir" "$log_dir"
chown slurm:slurm "$spool/slurmctld" "$log_dir"
cat > "$conf" << EOF
$marker
# A one-node cluster on this machine (localhost); rewritten on each run of the demo.
ClusterName=aobake-demo
SlurmctldHost=$node(127.0.0.1)
SlurmUser=slurm
SlurmdUser=root
AuthType=auth/munge
MpiDefault=none
# No cgroups (a container): processes are tracked by parent id, tasks are not confined, so slurmd
# loads no cgroup plugin and needs no cgroup.conf (Slurm 22.05).
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SlurmctldPidFile=$pid_dir/slurmctld.pid
SlurmdPidFile=$pid_dir/slurmd.pid
SlurmctldLogFile=$log_dir/slurmctld.log
SlurmdLogFile=$log_dir/slurmd.log
StateSaveLocation=$spool/slurmctld
SlurmdSpoolDir=$spool/slurmd
SchedulerType=sched/backfill
# Schedule batch jobs at once (default: up to 3 s later, which would add seconds per step here).
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# No accounting (no slurmdbd): sacct is not available; the demo polls squeue and scontrol.
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# Keep finished jobs in scontrol for 10 minutes, for the checks.
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=demo Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF

# ---- daemons --------------------------------------------------------------------------------------
# -c: ignore any saved state (there is none: the state folder is new).
rm -f "$pid_dir/slurmctld.pid" "$pid_dir/slurmd.pid"
slurmctld -c || die "slurmctld did not start (see $log_dir/slurmctld.log)"
for i in $(seq 1 100); do
  [ -s "$pid_dir/slurmctld.pid" ] && started_slurmctld=$(cat "$pid_dir/slurmctld.pid")
  [ -n "$started_slurmctld" ] && scontrol ping 2> /dev/null | grep -q UP && break
  [ "$i" -lt 100 ] || die "slurmctld does not answer (see $log_dir/slurmctld.log)"
  sleep 0.2
done
slurmd || die "slurmd did not start (see $log_dir/slurmd.log)"
for i in $(seq 1 100); do
  [ -s "$pid_dir/slurmd.pid" ] && started_slurmd=$(cat "$pid_dir/slurmd.pid") && break
  [ "$i" -lt 100 ] || die "slurmd wrote no pid file (see $log_dir/slurmd.log)"
  sleep 0.2
done
# Wait for the node to be idle; resume it if it came up drained or down.
state=""
for i in $(seq 1 150); do
  state=$(sinfo -h -n "$node" -o %T 2> /dev/null | head -n 1 || true)
  case $state in
    idle) break ;;
    drain* | down* | fail*) scontrol update nodename="$node" state=resume 2> /dev/null || true ;;
  esac
  [ "$i" -lt 150 ] || die "node $node is '$state', not idle, after 30 s (see $log_dir/slurmd.log, slurmctld.log)"
  sleep 0.2
done
say "Slurm $slurm_version up: node $node ($cpus CPUs) idle in partition demo"

# ---- the kit and the layout --------------------------------------------------------------------------
work=$(mktemp -d /tmp/aobake-slurm-demo.XXXXXX)
# Expand the glob once, so that both runs get the inputs in the same order (the order is recorded).
kit=(samples/kit/*.glb)
[ -e "${kit[0]}" ] || die "no samples/kit/*.glb"
read -r -a options <<< "$bake_options"
# The layout names its blocks ../../out/kit/NAME.bake.json (relative to itself); a copy in $work
# names them out/NAME.bake.json, i.e. $work/out, where both the local and the farm bake write.
sed 's#"\.\./\.\./out/kit/#"out/#' samples/layouts/dungeon.json > "$work/dungeon.json"
if grep -q '\.\./\.\./out/kit/' "$work/dungeon.json"; then die "rewriting the layout's block paths failed"; fi

# ---- local: one process ------------------------------------------------------------------------------
say "local bake of ${#kit[@]} blocks in one process"
t0=$(now)
"$aobake" bake "${kit[@]}" -o "$work/out" "${options[@]}" 2> "$work/local-bake.log" ||
  die "local bake failed (see $work/local-bake.log)"
t1=$(now)
"$aobake" assemble "$work/dungeon.json" -o "$work/level" > "$work/local-assemble.log" 2>&1 ||
  die "local assemble failed (see $work/local-assemble.log)"
t2=$(now)
t_local_bake=$(elapsed "$t0" "$t1")
t_local_assemble=$(elapsed "$t1" "$t2")
# Move the local results aside: the farm writes to the same paths, so the recorded commands match.
mv "$work/out" "$work/local-out"
mv "$work/level" "$work/local-level"

# ---- farm: 3 array tasks, then assemble ---------------------------------------------------------------
say "submitting $shards bake tasks and the assemble job"
t3=$(now)
ids=$(AOBAKE="$aobake" KIT="${kit[*]}" OUT="$work/out" BAKE_OPTIONS="$bake_options" \
  LAYOUT="$work/dungeon.json" ASSEMBLE_OUT="$work/level" \
  LOG_DIR="$work/logs" STATUS_DIR="$work/status" \
  scripts/slurm/submit.sh "$shards") || die "submit.sh failed"
bake_job=$(sed -n 's/^bake_job=//p' <<< "$ids")
assemble_job=$(sed -n 's/^assemble_job=//p' <<< "$ids")
if [ -z "$bake_job" ] || [ -z "$assemble_job" ]; then die "submit.sh printed no job ids: $ids"; fi
jobs_to_cancel="$bake_job $assemble_job"
say "bake array job $bake_job (tasks 0-$((shards - 1))), assemble job $assemble_job (afterok:$bake_job)"

# Wait until no job of the two is pending, running or completing.
while :; do
  active=$(active_jobs "$bake_job" "$assemble_job")
  [ -z "$active" ] && break
  if [ "$(elapsed "$t3" "$(now)" | cut -d. -f1)" -ge "$timeout_s" ]; then
    squeue -t all -j "$bake_job,$assemble_job" >&2 || true
    die "the jobs did not finish within $timeout_s s (still active: $(tr '\n' ' ' <<< "$active"))"
  fi
  sleep 0.5
done
t4=$(now)
jobs_to_cancel=""
t_farm=$(elapsed "$t3" "$t4")

# Every task and the assemble job: COMPLETED with exit code 0 (scontrol; and the jobs' own .rc files).
job_states=$(scontrol -o show job "$bake_job"; scontrol -o show job "$assemble_job")
bad=$(grep -v 'JobState=COMPLETED .*ExitCode=0:0' <<< "$job_states" || true)
if [ -n "$bad" ]; then
  tail -n 20 "$work"/logs/*.log >&2 || true
  die "a job did not complete: $(while IFS= read -r l; do
    grep -oE '\b(JobId|ArrayTaskId|JobState|Reason|ExitCode)=[^ ]+' <<< "$l" | tr '\n' ' '
    echo -n '; '
  done <<< "$bad")"
fi
tasks_done=$(grep -c 'JobState=COMPLETED' <<< "$job_states")
[ "$tasks_done" = $((shards + 1)) ] || die "expected $((shards + 1)) completed jobs, scontrol shows $tasks_done"
for f in $(seq -f "bake-%g.rc" 0 $((shards - 1))) assemble.rc; do
  [ "$(cat "$work/status/$f" 2> /dev/null)" = 0 ] || die "status file $work/status/$f is missing or not 0"
done
say "all jobs completed in $t_farm s"

# ---- compare ------------------------------------------------------------------------------------------
# files_in DIR: the paths of the files below DIR, relative to it, sorted.
files_in() {
  (cd "$1" && find . -type f | sed 's#^\./##' | LC_ALL=C sort)
}

# compare_dirs LOCAL FARM: the same files; .json equal except timings, everything else byte for byte.
compare_dirs() {
  local a=$1 b=$2 f
  diff <(files_in "$a") <(files_in "$b") > "$work/filelist.diff" ||
    die "the sets of files in $a and $b differ: $(cat "$work/filelist.diff")"
  binaries=0
  jsons=()
  while IFS= read -r f; do
    case $f in
      *.json) jsons+=("$f") ;;
      *)
        cmp -s "$a/$f" "$b/$f" || die "$b/$f differs from the local $a/$f"
        binaries=$((binaries + 1))
        ;;
    esac
  done < <(files_in "$a")
  /usr/bin/python3 - "$a" "$b" "${jsons[@]}" << 'PY' || die "JSON files of $b differ from the local ones (beyond timings)"
import json, sys

# Timing members, left out at any depth: the bake reports' seconds, phases and raysPerSecond, and
# the assemble manifest's compositeSeconds, writeSeconds and evaluationsPerSecond.
def timing(key):
    return key in ("seconds", "phases") or key.endswith("Seconds") or key.endswith("PerSecond")

def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if not timing(k)}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x

def first_difference(x, y, path="$"):
    if type(x) != type(y):
        return path
    if isinstance(x, dict):
        for k in sorted(set(x) | set(y)):
            if k not in x or k not in y:
                return f"{path}.{k}"
            d = first_difference(x[k], y[k], f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(x, list):
        if len(x) != len(y):
            return f"{path} (length)"
        for i, (u, v) in enumerate(zip(x, y)):
            d = first_difference(u, v, f"{path}[{i}]")
            if d:
                return d
        return None
    return None if x == y else path

a, b, names = sys.argv[1], sys.argv[2], sys.argv[3:]
failed = False
for n in names:
    with open(f"{a}/{n}") as f:
        x = strip(json.load(f))
    with open(f"{b}/{n}") as f:
        y = strip(json.load(f))
    if x != y:
        print(f"slurm_demo: {b}/{n} differs from the local one at {first_difference(x, y)}", file=sys.stderr)
        failed = True
sys.exit(1 if failed else 0)
PY
  json_count=${#jsons[@]}
}

compare_dirs "$work/local-out" "$work/out"
bake_binaries=$binaries
bake_jsons=$json_count
compare_dirs "$work/local-level" "$work/level"
level_binaries=$binaries
level_jsons=$json_count

# Each block baked by exactly one array task: the tasks' logs list the blocks they baked
# ("NAME: 64 x 64, ..."); together they must be the local bake's blocks, each once.
assignment=$(/usr/bin/python3 - "$work/local-out" "$work/logs" "$bake_job" "$shards" << 'PY'
import os, re, sys
local, logs, job, shards = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
blocks = sorted(f[: -len(".bake.json")] for f in os.listdir(local) if f.endswith(".bake.json"))
seen = {}
lines = []
for t in range(shards):
    path = f"{logs}/bake-{job}_{t}.log"
    with open(path) as f:
        text = f.read()
    baked = re.findall(r"^([^\s:]+): \d+ x \d+, ", text, re.M)
    m = re.search(rf"^shard {t}/{shards}: baking (\d+) of (\d+) blocks", text, re.M)
    if not m or int(m.group(1)) != len(baked) or int(m.group(2)) != len(blocks):
        sys.exit(f"{path}: expected 'shard {t}/{shards}: baking {len(baked)} of {len(blocks)} blocks'")
    for name in baked:
        if name in seen:
            sys.exit(f"block {name} baked by tasks {seen[name]} and {t}")
        seen[name] = t
    lines.append(f"  task {t}: {' '.join(baked)}")
missing = [b for b in blocks if b not in seen]
extra = [b for b in seen if b not in blocks]
if missing or extra:
    sys.exit(f"blocks baked by no task: {missing}; blocks not in the local bake: {extra}")
print("\n".join(lines))
PY
) || die "the array tasks did not bake each block exactly once (logs in $work/logs)"

instances=$(/usr/bin/python3 -c 'import json, sys; print(len(json.load(open(sys.argv[1]))["instances"]))' "$work/dungeon.json")
ok=1
t_end=$(now)
cat << EOF

aobake Slurm demo: OK
  cluster:         Slurm $slurm_version, 1 node ($node, $cpus CPUs), partition demo
  kit:             ${#kit[@]} blocks, bake $bake_options; layout dungeon ($instances instances)
  local bake:      $t_local_bake s (one process); local assemble: $t_local_assemble s
  farm run:        $t_farm s (submit to done: bake array $bake_job with $shards tasks, then assemble $assemble_job)
$assignment
  bake outputs:    $bake_binaries maps and PNGs byte-identical, $bake_jsons reports equal except timings
  level:           $level_binaries maps and PNGs byte-identical, $level_jsons manifest equal except timings
  total:           $(elapsed "$t_start" "$t_end") s (with starting Slurm; stopping it follows)
EOF

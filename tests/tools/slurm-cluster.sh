#!/usr/bin/env bash
# A real single-node SLURM cluster for the cluster test (tests/test_slurm.py), in a folder of its own.
#
#   slurm-cluster.sh up DIR     install what is missing (Debian packages, as root), write the configs
#                               under DIR, start munge, MariaDB, slurmdbd, slurmctld and slurmd, and
#                               wait until the node is idle; prints `export SLURM_CONF=DIR/slurm.conf`
#   slurm-cluster.sh down DIR   cancel its jobs, stop exactly the daemons `up` started (by the pids it
#                               recorded) and kill what its jobs left running
#   slurm-cluster.sh restart-controller DIR    stop slurmctld and start it again (a fault test)
#   slurm-cluster.sh job-processes DIR         list the pids of every live process of its jobs
#
# Accounting is on (slurmdbd + MariaDB): Snakemake's SLURM executor polls job states with sacct.
# Nothing is written outside DIR but the packages, munge's socket and /etc/slurm/slurm.conf (a link to
# DIR's, made only where none exists, removed by `down`: Snakemake's slurm-jobstep plugin 0.6.1 drops
# SLURM_CONF from the environment of the srun it starts inside a job, so srun reads the default path).
# Ports 16817-16819 and 13307 on 127.0.0.1.
set -euo pipefail
cmd=${1:?usage: slurm-cluster.sh up|down|restart-controller|job-processes DIR}
D=$(realpath -m "${2:?usage: slurm-cluster.sh up|down|restart-controller|job-processes DIR}")
PACKAGES="munge slurmctld slurmd slurmdbd slurm-client mariadb-server"
NODE=$(hostname -s)
export SLURM_CONF=$D/slurm.conf
# a cluster name of DIR's own: every process of its jobs carries it (SLURM_CLUSTER_NAME), so `down`
# finds them all, those that escaped their job step's tracking by being reparented to init included
CLUSTER=fm$(printf %s "$D" | sha1sum | cut -c1-10)

log() { echo "slurm-cluster: $*" >&2; }

install() {
  local missing=""
  for p in $PACKAGES; do dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"; done
  [ -z "$missing" ] && return 0
  [ "$(id -u)" = 0 ] || { log "missing packages:$missing (needs root and apt-get)"; exit 2; }
  log "installing:$missing"
  { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q $missing; } > "$D/apt.log" 2>&1 \
    || { log "apt-get failed: $D/apt.log"; exit 2; }
}

start() {  # NAME COMMAND...: start a daemon in the foreground mode, in the background; record its pid
  local name=$1; shift
  "$@" > "$D/log/$name.out" 2>&1 &
  echo $! > "$D/pids/$name"
}

wait_for() {  # SECONDS WHAT COMMAND...: poll until COMMAND succeeds, each try at most 5 s
  local t=$1 what=$2 end=$((SECONDS + $1)); shift 2
  while [ $SECONDS -lt $end ]; do timeout 5 "$@" >/dev/null 2>&1 && return 0; sleep 0.25; done
  log "timed out after ${t}s waiting for $what (logs: $D/log)"; exit 3
}

write_configs() {
  local cpus mem
  cpus=$(nproc)
  mem=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024))
  cat > "$D/slurm.conf" <<EOF
ClusterName=$CLUSTER
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/run/slurmctld.pid
SlurmdPidFile=$D/run/slurmd.pid
SlurmctldLogFile=$D/log/slurmctld.log
SlurmdLogFile=$D/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=task=1
JobAcctGatherParams=OverMemoryKill
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=127.0.0.1
AccountingStoragePort=16819
AccountingStoreFlags=job_comment
ReturnToService=2
SchedulerType=sched/backfill
MpiDefault=none
InactiveLimit=0
KillWait=5
MinJobAge=300
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=compute Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
  cat > "$D/slurmdbd.conf" <<EOF
AuthType=auth/munge
DbdHost=localhost
DbdAddr=127.0.0.1
DbdPort=16819
SlurmUser=root
PidFile=$D/run/slurmdbd.pid
LogFile=$D/log/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=13307
StorageUser=slurm
StoragePass=slurm
StorageLoc=slurm_acct_db
EOF
  chmod 600 "$D/slurmdbd.conf"
}

up() {
  mkdir -p "$D"/{pids,log,run,state,spool,munge,mysql}
  install
  write_configs
  # munge on its default socket (Slurm's clients reach munge there whatever AuthInfo says); one already
  # answering there is used and left alone, else ours starts with its own key
  if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    [ -f "$D/munge/munge.key" ] || dd if=/dev/urandom of="$D/munge/munge.key" bs=1024 count=1 status=none
    chmod 700 "$D/munge"; chmod 400 "$D/munge/munge.key"; mkdir -p /run/munge
    start munged munged --foreground --force --key-file="$D/munge/munge.key" --pid-file="$D/run/munged.pid" \
      --log-file="$D/log/munged.log" --seed-file="$D/munge/munge.seed"
    wait_for 10 munge sh -c "munge -n | unmunge"
  fi
  # MariaDB for slurmdbd, on a loopback port
  [ -d "$D/mysql/mysql" ] || mariadb-install-db --datadir="$D/mysql" --user=root --skip-test-db > "$D/log/mariadb-install.log" 2>&1
  start mariadbd mariadbd --no-defaults --datadir="$D/mysql" --socket="$D/run/mysql.sock" --bind-address=127.0.0.1 \
    --port=13307 --pid-file="$D/run/mariadb.pid" --user=root --log-error="$D/log/mariadb.log"
  wait_for 30 MariaDB mariadb --no-defaults --socket="$D/run/mysql.sock" -u root -e "select 1"
  mariadb --no-defaults --socket="$D/run/mysql.sock" -u root -e \
    "CREATE USER IF NOT EXISTS 'slurm'@'127.0.0.1' IDENTIFIED BY 'slurm'; GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';"
  start slurmdbd slurmdbd -D
  wait_for 30 slurmdbd sacctmgr -n list cluster
  sacctmgr -i add cluster "$CLUSTER" > /dev/null 2>&1 || true
  if [ ! -e /etc/slurm/slurm.conf ]; then
    mkdir -p /etc/slurm && ln -s "$D/slurm.conf" /etc/slurm/slurm.conf && echo /etc/slurm/slurm.conf > "$D/pids/conf-link"
  elif [ "$(realpath /etc/slurm/slurm.conf)" != "$D/slurm.conf" ]; then
    log "warning: /etc/slurm/slurm.conf is another cluster's: srun inside jobs will read it"
  fi
  start slurmctld slurmctld -D -i
  start slurmd slurmd -D
  wait_for 60 "an idle node" sh -c "sinfo -h -N -o %T | grep -qx idle"
  log "up: $(sinfo -h -N -o '%N %T %c CPUs %m MB') (partition compute)"
  echo "export SLURM_CONF=$SLURM_CONF"
}

stop() {  # NAME: stop the daemon this script started, by its recorded pid
  local f=$D/pids/$1 pid
  [ -f "$f" ] || return 0
  pid=$(cat "$f")
  if kill -0 "$pid" 2>/dev/null; then
    kill "$pid"
    for _ in $(seq 1 40); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid"
  fi
  rm -f "$f"
}

job_processes() {  # the pids of every live process of this cluster's jobs
  local f
  for f in /proc/[0-9]*/environ; do
    grep -qxz "SLURM_CLUSTER_NAME=$CLUSTER" "$f" 2>/dev/null && basename "$(dirname "$f")"
  done
  return 0
}

down() {
  # cancel what is still queued or running, so no job outlives the cluster
  if [ -f "$D/pids/slurmctld" ] && timeout 10 scontrol ping >/dev/null 2>&1; then
    timeout 10 scancel --full --user="$(id -un)" 2>/dev/null || true
    for _ in $(seq 1 60); do [ -z "$(timeout 5 squeue -h 2>/dev/null)" ] && break; sleep 0.5; done
  fi
  for name in slurmd slurmctld slurmdbd mariadbd munged; do stop $name; done
  # job steps (slurmstepd daemonizes away from slurmd): ours carry this cluster's SLURM_CONF
  for pid in $(pgrep -x slurmstepd || true); do
    if tr '\0' '\n' < "/proc/$pid/environ" 2>/dev/null | grep -qx "SLURM_CONF=$SLURM_CONF"; then kill -9 "$pid"; fi
  done
  # what the jobs started and left behind: a process whose parent exits is reparented to init, where
  # proctrack/linuxproc no longer finds it, so neither scancel nor its step's end kills it
  for pid in $(job_processes); do kill -9 "$pid" 2>/dev/null || true; done
  if [ -f "$D/pids/conf-link" ]; then rm -f "$(cat "$D/pids/conf-link")" "$D/pids/conf-link"; fi
  log "down: stopped the daemons started in $D"
}

case $cmd in
  up) up ;;
  down) down ;;
  job-processes) job_processes ;;
  restart-controller)
    stop slurmctld
    start slurmctld slurmctld -D
    wait_for 60 slurmctld scontrol ping ;;
  *) log "unknown command $cmd: up, down, restart-controller or job-processes"; exit 2 ;;
esac

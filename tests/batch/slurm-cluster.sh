#!/usr/bin/env bash
# A single-node Slurm cluster of its own (munged + slurmctld + slurmd, Debian's slurm-wlm and
# munge), everything under one folder: slurm.conf, the munge key, state, spool, logs, sockets,
# on loopback ports nobody else uses. Run as root (slurmd starts the job steps).
#
#   source tests/batch/slurm-cluster.sh
#   cluster_start DIR      # exports SLURM_CONF; returns non-zero (with the logs' tail) on failure
#   cluster_stop DIR       # stops the three daemons started by cluster_start; safe to call twice
#
# The plugins need no cgroup or systemd: ProctrackType=proctrack/linuxproc, TaskPlugin=task/none,
# no accounting, no job completion log.

cluster_missing() {  # prints what this machine lacks for the cluster, nothing when it has it all
    local p
    for p in munged slurmctld slurmd sbatch squeue sinfo scancel; do
        command -v "$p" >/dev/null 2>&1 || [ -x "/usr/sbin/$p" ] || echo "$p"
    done
    [ "$(id -u)" -eq 0 ] || echo "root (slurmd must run as root to start job steps)"
}

_cluster_free_port() {  # a loopback TCP port nobody listens on, from a range keyed by our pid
    local p=$((20000 + ($$ * 7 + RANDOM) % 30000))
    while ss -Hltn "sport = :$p" 2>/dev/null | grep -q . ||
        ss -Hltn "sport = :$((p + 1))" 2>/dev/null | grep -q .; do
        p=$((p + 2))
    done
    echo "$p"
}

cluster_start() {
    local d="$1"
    mkdir -p "$d"/{state,spool,log,munge}
    chmod 700 "$d" "$d/munge"
    local node port
    node="$(hostname -s)"
    port="$(_cluster_free_port)"
    # munge: a fresh key and a socket of our own, so a system munged (if any) is left alone.
    dd if=/dev/urandom of="$d/munge/munge.key" bs=1024 count=1 status=none
    chmod 400 "$d/munge/munge.key"
    PATH="/usr/sbin:$PATH" munged --force --key-file="$d/munge/munge.key" \
        --socket="$d/munge/munge.sock" --pid-file="$d/munge/munged.pid" \
        --log-file="$d/log/munged.log" --seed-file="$d/munge/munged.seed" ||
        { echo "munged did not start:"; tail -n 20 "$d/log/munged.log"; return 1; }
    cat >"$d/slurm.conf" <<EOF
ClusterName=clearview-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$d/munge/munge.sock
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/log/slurmctld.log
SlurmdLogFile=$d/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MailProg=/bin/true
MinJobAge=300
KillWait=5
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=clearview Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
    export SLURM_CONF="$d/slurm.conf"
    /usr/sbin/slurmctld -f "$SLURM_CONF" -i ||
        { echo "slurmctld did not start:"; tail -n 20 "$d/log/slurmctld.log"; return 1; }
    /usr/sbin/slurmd -f "$SLURM_CONF" ||
        { echo "slurmd did not start:"; tail -n 20 "$d/log/slurmd.log"; return 1; }
    # Up when the node takes jobs (idle), within 30 s.
    local i state=""
    for ((i = 0; i < 150; i++)); do
        state="$(sinfo -h -N -o '%T' 2>/dev/null | head -n 1)"
        [ "$state" = idle ] && return 0
        sleep 0.2
    done
    echo "the Slurm node did not become idle (state: ${state:-no answer}):"
    tail -n 20 "$d/log/slurmctld.log" "$d/log/slurmd.log"
    return 1
}

_cluster_kill() {  # pidfile: SIGTERM, then SIGKILL after 10 s
    local f="$1" pid i
    [ -s "$f" ] || return 0
    pid="$(cat "$f")"
    kill "$pid" 2>/dev/null || return 0
    for ((i = 0; i < 50; i++)); do
        kill -0 "$pid" 2>/dev/null || return 0
        sleep 0.2
    done
    kill -9 "$pid" 2>/dev/null
}

cluster_stop() {
    local d="$1"
    [ -n "$d" ] || return 0
    _cluster_kill "$d/slurmd.pid"
    _cluster_kill "$d/slurmctld.pid"
    _cluster_kill "$d/munge/munged.pid"
    rm -f "$d/slurmd.pid" "$d/slurmctld.pid" "$d/munge/munged.pid"
}

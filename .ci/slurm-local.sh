#!/usr/bin/env bash
# A real one-node Slurm on this machine, for the sweep's Slurm test (docs/cluster.md,
# "Tested against a real Slurm"): munged, slurmctld and slurmd as root, without systemd or
# cgroups, everything but munge's key under $CHEERIOS_SLURM_DIR (default /tmp/cheerios-slurm).
#
#   bash .ci/slurm-local.sh up     # start what is not running; wait until the node is idle
#   bash .ci/slurm-local.sh down   # stop the daemons that `up` started, by their process ids
#
# Callers export SLURM_CONF="$CHEERIOS_SLURM_DIR/slurm.conf" so that sbatch, squeue and
# scontrol find this cluster. The packages come from Debian (`apt-get install -y slurm-wlm
# munge`, which .ci/run does when they are missing). When a daemon does not start, `up` says
# which, prints the end of its log and exits 1: the test then fails, it is never faked.
set -euo pipefail

D=${CHEERIOS_SLURM_DIR:-/tmp/cheerios-slurm}
export SLURM_CONF="$D/slurm.conf"
H=$(hostname -s)

log_tail() {
    for f in "$D"/log/*.log /var/log/munge/munged.log; do
        [ -f "$f" ] && { echo "---- last lines of $f"; tail -n 40 "$f"; }
    done
    return 0
}

die() {
    echo "slurm-local: $*" >&2
    log_tail >&2
    exit 1
}

alive() { [ -n "${1:-}" ] && kill -0 "$1" 2>/dev/null; }

up() {
    for tool in munged munge unmunge slurmctld slurmd sbatch squeue sinfo scontrol; do
        command -v "$tool" >/dev/null || die "$tool is not installed (apt-get install -y slurm-wlm munge)"
    done
    mkdir -p "$D/state" "$D/spool" "$D/log"
    # munge: reuse a running munged; otherwise start one (as the munge user) and remember it.
    if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
        [ -f /etc/munge/munge.key ] || {
            if command -v mungekey >/dev/null; then mungekey --create; else /usr/sbin/create-munge-key -f; fi
            chown munge:munge /etc/munge/munge.key
        }
        mkdir -p /run/munge /var/log/munge && chown munge:munge /run/munge /var/log/munge
        su -s /bin/sh munge -c /usr/sbin/munged || die "munged did not start"
        for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
        munge -n | unmunge >/dev/null 2>&1 || die "munged started but munge -n | unmunge fails"
        cat /run/munge/munged.pid > "$D/munged.started"
    fi
    cat > "$SLURM_CONF" <<CONF
# Written by .ci/slurm-local.sh: one node, the daemons as root, no cgroups, no accounting.
ClusterName=cheerios-local
SlurmctldHost=$H
SlurmUser=root
AuthType=auth/munge
MpiDefault=none
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmctldLogFile=$D/log/slurmctld.log
SlurmdLogFile=$D/log/slurmd.log
NodeName=$H CPUs=$(nproc) RealMemory=2000 State=UNKNOWN
PartitionName=main Nodes=$H Default=YES MaxTime=INFINITE State=UP
CONF
    if ! alive "$(cat "$D/slurmctld.pid" 2>/dev/null)"; then
        slurmctld || die "slurmctld did not start"
    fi
    if ! alive "$(cat "$D/slurmd.pid" 2>/dev/null)"; then
        slurmd || die "slurmd did not start"
    fi
    for _ in $(seq 60); do
        state=$(sinfo -h -N -o %T 2>/dev/null | head -n 1 || true)
        [ "$state" = idle ] && { echo "slurm-local: node $H idle (SLURM_CONF=$SLURM_CONF)"; return 0; }
        sleep 0.5
    done
    die "the node is not idle after 30 s (sinfo says: '${state:-nothing}')"
}

down() {
    for name in slurmd slurmctld; do
        pid=$(cat "$D/$name.pid" 2>/dev/null || true)
        if alive "$pid"; then
            kill "$pid"
            for _ in $(seq 50); do alive "$pid" || break; sleep 0.1; done
            alive "$pid" && kill -9 "$pid"
            echo "slurm-local: stopped $name ($pid)"
        fi
    done
    if [ -f "$D/munged.started" ]; then
        pid=$(cat "$D/munged.started")
        alive "$pid" && kill "$pid" && echo "slurm-local: stopped munged ($pid)"
        rm -f "$D/munged.started"
    fi
}

case "${1:-}" in
    up) up ;;
    down) down ;;
    *) echo "usage: $0 up|down" >&2; exit 2 ;;
esac

#!/usr/bin/env bash
# A single-node Slurm cluster on this machine (Debian's slurm-wlm and munge), for trying
# `rtsim sweep --slurm` and for its test: munged, slurmctld and slurmd on localhost, with a
# private configuration that leaves /etc/slurm alone.
#
#   scripts/slurm-local.sh start [DIR]   write DIR/slurm.conf, start the daemons, wait until the
#                                        node is idle; prints `export SLURM_CONF=DIR/slurm.conf`
#   scripts/slurm-local.sh stop  [DIR]   stop slurmd and slurmctld started from DIR
#
# DIR defaults to /tmp/rtsim-slurm. Needs root (slurmd runs jobs as their users) and the
# packages slurm-wlm and munge (scripts/install-deps.sh installs them). Starting is idempotent:
# a cluster already answering from DIR is reused.
set -euo pipefail

cmd=${1:-}
dir=${2:-/tmp/rtsim-slurm}
conf=$dir/slurm.conf

die() { echo "slurm-local: error: $*" >&2; exit 1; }

stop() {
  for d in slurmd slurmctld; do
    if [[ -f $dir/$d.pid ]]; then
      kill "$(cat "$dir/$d.pid")" 2>/dev/null || true
      rm -f "$dir/$d.pid"
    fi
  done
}

start_munge() {
  if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then return; fi
  [[ -f /etc/munge/munge.key ]] || die "/etc/munge/munge.key is missing (is munge installed?)"
  install -d -o munge -g munge -m 0755 /run/munge
  runuser -u munge -- /usr/sbin/munged
  for _ in $(seq 50); do
    munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && return
    sleep 0.1
  done
  die "munged did not start"
}

write_conf() {
  local host cpus mem
  host=$(hostname -s)
  cpus=$(nproc)
  mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
  install -d "$dir/state" "$dir/spool" "$dir/log"
  cat >"$conf" <<EOF
# Written by rtsim's scripts/slurm-local.sh: one node, this machine.
ClusterName=rtsim-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=5
Waittime=0
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

node_idle() {
  SLURM_CONF=$conf sinfo -h -o '%t' 2>/dev/null | grep -Eq '^(idle|mix|alloc)'
}

start() {
  [[ $(id -u) -eq 0 ]] || die "needs root (slurmd runs jobs as their users)"
  command -v slurmctld >/dev/null && command -v slurmd >/dev/null ||
    die "slurmctld/slurmd not found: install slurm-wlm (scripts/install-deps.sh does)"
  start_munge
  if [[ -f $conf ]] && node_idle; then
    echo "export SLURM_CONF=$conf"
    return
  fi
  stop
  write_conf
  slurmctld -f "$conf"
  slurmd -f "$conf"
  for _ in $(seq 300); do
    if node_idle; then
      echo "export SLURM_CONF=$conf"
      return
    fi
    sleep 0.2
  done
  echo "--- slurmctld.log" >&2; tail -20 "$dir/log/slurmctld.log" >&2 || true
  echo "--- slurmd.log" >&2; tail -20 "$dir/log/slurmd.log" >&2 || true
  die "the node did not become idle within 60 s"
}

case $cmd in
  start) start ;;
  stop) stop ;;
  *) echo "usage: $0 start|stop [DIR]" >&2; exit 2 ;;
esac

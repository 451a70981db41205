#!/usr/bin/env bash
# A single-node Slurm of its own, for the farm test (tests/cli/farm_test.cpp) and the farm bench
# (bench/farm_bench.sh): Debian's slurm-wlm and munge, run as root, the controller and the node
# `gbnode` at 127.0.0.1 (not the host name: it need not resolve, and a daemon looking it up waits
# on the resolver), state, logs and slurm.conf under DIR.
#
#   scripts/slurm-single-node.sh start DIR [CPUS]   # exit 0 once the node is idle; else 1 and why
#   scripts/slurm-single-node.sh stop DIR
#   scripts/slurm-single-node.sh logs DIR            # the daemons' last lines
#
# Then `SLURM_CONF=DIR/slurm.conf` for sbatch, squeue, scontrol. Every daemon command is bounded
# by `timeout`: a daemon that cannot reach munge or its peer waits in the foreground for ever.
set -uo pipefail

usage() {
  echo "usage: scripts/slurm-single-node.sh start|stop|logs DIR [CPUS]" >&2
  exit 2
}
(($# >= 2)) || usage
command=$1
dir=$(realpath -m "$2")
cpus=${3:-$(nproc)}
conf=$dir/slurm.conf
export SLURM_CONF=$conf

logs() {
  tail -n 15 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" 2>&1
}

# A socket left by a munged that died does not answer: ask for a credential instead.
munge_answers() {
  timeout 10 munge -n </dev/null 2>/dev/null | timeout 10 unmunge >/dev/null 2>&1
}

start() {
  if [[ $(id -u) != 0 ]]; then
    echo "not root (slurmd runs as root)"
    return 1
  fi
  if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    echo "slurm-wlm and munge are not installed (scripts/install-deps.sh --test)"
    return 1
  fi
  if ! munge_answers; then
    mkdir -p /run/munge && chown munge:munge /run/munge
    [[ -f /etc/munge/munge.key ]] || timeout 30 mungekey --create >/dev/null 2>&1
    local started
    started=$(timeout 30 munged --force </dev/null 2>&1)
    if ! munge_answers; then
      echo "munged did not start: $started"
      return 1
    fi
  fi
  mkdir -p "$dir/state" "$dir/log"
  # slurmstepd's sockets live in the spool folder, and a socket's path has at most 107 bytes.
  local spool
  if ! spool=$(mktemp -d /tmp/gbslurm-XXXXXX); then
    echo "cannot create a spool folder in /tmp"
    return 1
  fi
  echo "$spool" >"$dir/spool"
  cat >"$conf" <<EOF
ClusterName=glovebake-test
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
ReturnToService=2
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$dir/state
SlurmdSpoolDir=$spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
MinJobAge=600
NodeName=gbnode NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=2000 State=UNKNOWN
PartitionName=farm Nodes=gbnode Default=YES MaxTime=INFINITE State=UP
EOF
  local out code
  out=$(timeout 60 slurmctld -f "$conf" </dev/null 2>&1)
  code=$?
  if ((code != 0)); then
    echo "slurmctld did not start (exit $code): $out $(logs)"
    return 1
  fi
  out=$(timeout 60 slurmd -N gbnode -f "$conf" </dev/null 2>&1)
  code=$?
  if ((code != 0)); then
    echo "slurmd did not start (exit $code): $out $(logs)"
    return 1
  fi
  for _ in $(seq 100); do
    if timeout 10 sinfo -h -o %T 2>&1 | grep -q idle; then return 0; fi
    sleep 0.2
  done
  echo "the node did not come up: $(timeout 10 sinfo 2>&1) $(logs)"
  return 1
}

stop() {
  if [[ -f $conf ]]; then
    timeout 30 scontrol shutdown >/dev/null 2>&1
    for _ in $(seq 50); do
      pgrep -f "$conf" >/dev/null || break
      sleep 0.1
    done
  fi
  if [[ -f $dir/spool ]]; then
    rm -rf "$(cat "$dir/spool")" "$dir/spool"
  fi
}

case $command in
  start) start ;;
  stop) stop ;;
  logs) logs ;;
  *) usage ;;
esac

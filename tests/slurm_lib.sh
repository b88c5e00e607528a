# Shared by tests/cli_sweep_slurm.sh and cli_lammps_slurm.sh (sourced): a private one-node Slurm
# cluster on this machine, its own munged, slurmctld and slurmd, configuration, ports and spool
# folders under a test's temporary folder; nothing of the machine's own Slurm, if any, is touched.
# Needs root (slurmd runs jobs as their user) and Debian's slurm-wlm and munge.

# slurm_check_tools: exit 77 (CTest's SKIP_RETURN_CODE) without the tools or root.
slurm_check_tools() {
    local tool
    for tool in munged slurmctld slurmd sbatch scancel squeue sinfo; do
        command -v "$tool" >/dev/null 2>&1 || PATH=$PATH:/usr/sbin
        command -v "$tool" >/dev/null 2>&1 || { echo "SKIP: $tool not found (Debian's slurm-wlm, munge)"; exit 77; }
    done
    [ "$(id -u)" -eq 0 ] || { echo "SKIP: a private slurmd needs root"; exit 77; }
}

# slurm_test_setup: a test's temporary folder in tmp (removed at exit unless KEEP is set, the
# daemons in pids stopped first), fail = 0 and err MESSAGE (prints it, sets fail = 1).
slurm_test_setup() {
    tmp=$(mktemp -d)
    pids=()
    fail=0
    trap slurm_test_cleanup EXIT
}
slurm_test_cleanup() {
    slurm_stop
    if [ -n "${KEEP:-}" ]; then echo "kept $tmp"; else rm -rf "$tmp"; fi
}
err() {
    echo "FAIL $*"
    fail=1
}

# slurm_start DIR: the cluster's files under DIR, SLURM_CONF exported, the daemons' pids appended
# to the caller's pids array (slurm_stop ends them); one node (this machine, all its CPUs), one
# partition, ports away from Slurm's 6817/6818. Exits 77 when munged cannot start; returns 1,
# with the logs printed, when the node does not come up within 30 s.
slurm_start() {
    local tmp=$1 node port sock
    node=$(hostname -s)
    port=$((20000 + $$ % 20000))
    mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/log"
    head -c 1024 /dev/urandom >"$tmp/munge/key"
    chmod 700 "$tmp/munge"
    chmod 400 "$tmp/munge/key"
    sock=$tmp/munge/socket
    munged --force --socket="$sock" --key-file="$tmp/munge/key" --pid-file="$tmp/munge/pid" \
        --seed-file="$tmp/munge/seed" --log-file="$tmp/log/munged.log" || { echo "SKIP: munged did not start"; cat "$tmp/log/munged.log"; exit 77; }
    pids+=("$(cat "$tmp/munge/pid")")
    export SLURM_CONF=$tmp/slurm.conf
    cat >"$SLURM_CONF" <<EOF_CONF
ClusterName=granflowtest
SlurmctldHost=$node
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
KillWait=5
NodeName=$node CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
EOF_CONF
    slurmctld -D -i >"$tmp/log/slurmctld.out" 2>&1 &
    pids+=($!)
    slurmd -D -N "$node" >"$tmp/log/slurmd.out" 2>&1 &
    pids+=($!)
    local _
    for _ in $(seq 1 60); do
        if sinfo -h -o %t 2>/dev/null | grep -q idle; then
            echo "private Slurm up: $(sinfo -h -o '%P %D %t %N')"
            return 0
        fi
        sleep 0.5
    done
    echo "FAIL the private Slurm did not come up"
    sinfo 2>&1
    tail -20 "$tmp/log/slurmctld.log" "$tmp/log/slurmd.log" "$tmp/log/"*.out 2>/dev/null
    return 1
}

# slurm_stop: the daemons started by slurm_start (TERM, then KILL).
slurm_stop() {
    local p
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
    sleep 0.5
    for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done
}

# slurm_wait JOB SECONDS: until the job has left the queue; 1 (and the job cancelled) if it has not.
slurm_wait() {
    local _
    for _ in $(seq 1 $(($2 * 2))); do
        [ -z "$(squeue -h -j "$1" -o %T 2>/dev/null)" ] && return 0
        sleep 0.5
    done
    echo "FAIL job $1 still $(squeue -h -j "$1" -o %T 2>/dev/null) after $2 s"
    scancel "$1"
    return 1
}

#!/bin/sh
# test/cli/slurm.sh: examples/batch/slurm on a single-node Slurm started here: munged,
# slurmctld and slurmd with their key, configuration, state and logs in this test's own
# folder, on 127.0.0.1 and ports of their own.  It submits the frames array and the tiles
# array with its dependent stitch job (submit-tiles.sh), waits at most 180 s, compares every
# output with a local render byte for byte, and stops the daemons it started.  Skipped, with
# the reason, without Slurm and munge (apt-get install slurm-wlm munge) or without root.
. test/cli_lib.sh
for b in munged slurmctld slurmd sbatch squeue; do
  command -v $b >/dev/null 2>&1 || { echo "$b not found (apt-get install slurm-wlm munge)"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "not root: slurmd runs the jobs as root here"; exit 77; }
U=$(pwd)/$UTAH
EX=$(pwd)/examples/batch/slurm
SC=$(pwd)/scenes
C=$T/slurm
mkdir -p "$C/state" "$C/spool" "$C/run"
export SLURM_CONF="$C/slurm.conf"
stop() {   # the daemons this test started, by their pid files; waits up to 10 s for each
  for p in slurmd slurmctld munged; do
    [ -f "$C/$p.pid" ] || continue
    pid=$(cat "$C/$p.pid")
    kill "$pid" 2>/dev/null
    k=0
    while kill -0 "$pid" 2>/dev/null && [ $k -lt 20 ]; do sleep 0.5; k=$((k + 1)); done
    rm -f "$C/$p.pid"
  done
}
trap 'stop; rm -rf "$T"' EXIT
dd if=/dev/urandom of="$C/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$C/munge.key"
munged -f --key-file="$C/munge.key" -S "$C/munge.sock" --log-file="$C/munged.log" \
  --pid-file="$C/munged.pid" --seed-file="$C/munged.seed" ||
  { echo "munged did not start:"; cat "$C/munged.log"; exit 1; }
port=$((20000 + $$ % 20000))
host=$(hostname -s)
cat >"$SLURM_CONF" <<EOF
ClusterName=utah$$
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$C/munge.sock
CredType=cred/munge
StateSaveLocation=$C/state
SlurmdSpoolDir=$C/spool
SlurmctldPidFile=$C/slurmctld.pid
SlurmdPidFile=$C/slurmd.pid
SlurmctldLogFile=$C/slurmctld.log
SlurmdLogFile=$C/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
SwitchType=switch/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=utah Nodes=ALL Default=YES MaxTime=10 State=UP
EOF
slurmctld -f "$SLURM_CONF" && slurmd -f "$SLURM_CONF" ||
  { echo "FAIL: the Slurm daemons did not start"; tail -20 "$C"/slurm*.log; exit 1; }
# ready when the node reports idle (at most 30 s)
i=0
until [ "$(sinfo -h -o %t 2>/dev/null)" = "idle" ]; do
  i=$((i + 1))
  if [ $i -gt 60 ]; then
    echo "FAIL: the node is not idle after 30 s: $(sinfo 2>&1 | tail -1)"; tail -20 "$C"/slurm*.log
    exit 1
  fi
  sleep 0.5
done

cd "$C/run"
# the frames array: one frame per task
j1=$(SCENE=$SC/teapot_turn.utah OUT=$C/run/frames/f%04d.ppm UTAH=$U ARGS="-W 64 -H 48" \
     sbatch --parsable --export=ALL --array=1-4 "$EX/frames.sbatch") ||
  { echo "FAIL: sbatch frames"; exit 1; }
# the same frames two per task
j2=$(SCENE=$SC/teapot_turn.utah OUT=$C/run/blocks/f%04d.ppm UTAH=$U ARGS="-W 64 -H 48" \
     FRAMES=1-4 BLOCK=2 sbatch --parsable --export=ALL --array=0-1 "$EX/frames.sbatch") ||
  { echo "FAIL: sbatch frames in blocks"; exit 1; }
# the tiles array and the stitch job that waits for it
jobs=$(UTAH=$U EXT=ppm ARGS="--ss 2 --filter tent3" \
       sh "$EX/submit-tiles.sh" "$SC/demo.utah" 90 60 3 2 "$C/run/parts" "$C/run/stitched.ppm") ||
  { echo "FAIL: submit-tiles.sh"; exit 1; }
ids="${j1%%;*},${j2%%;*},$(echo "$jobs" | tr ' ' ',')"
i=0
while [ -n "$(squeue -h -j "$ids" 2>/dev/null)" ]; do
  i=$((i + 1))
  if [ $i -gt 180 ]; then
    echo "FAIL: the jobs did not finish in 180 s:"; squeue; tail -20 "$C"/slurm*.log
    fails=$((fails + 1)); break
  fi
  sleep 1
done
cd - >/dev/null
expect_exit 0 "$UTAH" render scenes/teapot_turn.utah -W 64 -H 48 --frames 1-4 -o "$T/f%04d.ppm"
for n in 0001 0002 0003 0004; do
  cmp -s "$C/run/frames/f$n.ppm" "$T/f$n.ppm" ||
    { echo "FAIL: Slurm frame $n differs or is missing"; cat "$C"/run/*.log; fails=$((fails + 1)); }
  cmp -s "$C/run/blocks/f$n.ppm" "$T/f$n.ppm" ||
    { echo "FAIL: Slurm block frame $n differs or is missing"; cat "$C"/run/*.log; fails=$((fails + 1)); }
done
expect_exit 0 "$UTAH" render scenes/demo.utah -W 90 -H 60 --ss 2 --filter tent3 -o "$T/full.ppm"
cmp -s "$C/run/stitched.ppm" "$T/full.ppm" ||
  { echo "FAIL: the stitched Slurm tiles differ or are missing"; cat "$C"/run/*.log; fails=$((fails + 1)); }
[ "$(ls "$C/run/parts"/tile*.ppm | wc -l)" -eq 6 ] || { echo "FAIL: not 6 tiles"; fails=$((fails + 1)); }
stop
finish

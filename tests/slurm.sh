#!/usr/bin/env bash
# The Slurm workflow for real: installs Debian's slurm-wlm and munge (apt, as root) if missing,
# starts a single-node cluster on localhost (munged, slurmctld, slurmd from
# deploy/slurm/slurm.conf, all private to a temporary directory and on their own ports),
# submits deploy/slurm/render-array.sh as a 4-task array and deploy/slurm/merge.sh with
# --dependency=afterok on it, waits (with a timeout), and checks that the merged EXR is
# bit-identical to a local single-process render (every channel; and the PNGs byte for byte).
# The cluster is stopped afterwards by process id. If anything cannot start, the test FAILS and
# says why. Run by .ci/run after the test suite (it uses the ci-profile binary).
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$(date +%s)
SCENE=$PWD/scenes/fig5.toml
FLAGS=(--spp 64 --width 64 --height 32)
TIMEOUT=${DUSK_SLURM_TIMEOUT:-300}
CTLD_PORT=${DUSK_SLURM_CTLD_PORT:-16817}
SLURMD_PORT=${DUSK_SLURM_SLURMD_PORT:-16818}

state=""
pids=()
show_logs() {
  [ -n "$state" ] || return 0
  for f in "$state"/*.out "$state"/*.log "$state"/work/*.out; do
    [ -f "$f" ] || continue
    echo "---- $f (last lines)" >&2
    tail -n 20 "$f" >&2
  done
}
fail() {
  echo "tests/slurm.sh: FAIL: $*" >&2
  show_logs
  exit 1
}
cleanup() {
  # Stop what this script started, by process id, newest first.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill "${pids[i]}" 2>/dev/null || true
  done
  for p in "${pids[@]}"; do
    wait "$p" 2>/dev/null || true
  done
  if [ -n "$state" ]; then
    rm -rf "$state"
  fi
}
trap cleanup EXIT

# Packages.
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null \
  || ! command -v sbatch >/dev/null; then
  [ "$(id -u)" = 0 ] || fail "slurm-wlm and munge are not installed, and installing them needs root"
  echo "tests/slurm.sh: installing slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq || fail "apt-get update failed"
  apt-get install -y -qq slurm-wlm munge >/dev/null || fail "apt-get install slurm-wlm munge failed"
fi
t_install=$(date +%s)

# The binaries: the ci profile's, which `cargo test --profile ci` has built already.
cargo build --profile ci --bin dusk --example exr_equal -q || fail "cannot build dusk"
DUSK=$PWD/target/ci/dusk
EXR_EQUAL=$PWD/target/ci/examples/exr_equal

# The cluster's configuration, state and logs, private to this run.
state=$(mktemp -d /tmp/dusk-slurm.XXXXXX)
mkdir -p "$state/slurmctld" "$state/slurmd" "$state/work" "$state/parts"
host=$(hostname -s)
sed -e "s|@STATE@|$state|g" -e "s|@HOST@|$host|g" -e "s|@CPUS@|$(nproc)|g" \
  -e "s|@CTLD_PORT@|$CTLD_PORT|g" -e "s|@SLURMD_PORT@|$SLURMD_PORT|g" \
  deploy/slurm/slurm.conf >"$state/slurm.conf"
export SLURM_CONF=$state/slurm.conf
for port in "$CTLD_PORT" "$SLURMD_PORT"; do
  if (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
    fail "port $port is in use (set DUSK_SLURM_CTLD_PORT / DUSK_SLURM_SLURMD_PORT)"
  fi
done

# munged with its own key and socket.
dd if=/dev/urandom of="$state/munge.key" bs=1024 count=1 status=none
chmod 400 "$state/munge.key"
munged -F --force --key-file="$state/munge.key" --socket="$state/munge.socket" \
  --pid-file="$state/munged.pid" --log-file="$state/munged.log" --seed-file="$state/munged.seed" \
  >"$state/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do
  [ -S "$state/munge.socket" ] && break
  sleep 0.1
done
[ -S "$state/munge.socket" ] || fail "munged did not start (no socket $state/munge.socket)"
kill -0 "${pids[0]}" 2>/dev/null || fail "munged exited"

slurmctld -D -f "$SLURM_CONF" >"$state/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$host" >"$state/slurmd.out" 2>&1 &
pids+=($!)
ready=""
for _ in $(seq 60); do
  for p in "${pids[@]}"; do
    kill -0 "$p" 2>/dev/null || fail "a Slurm daemon exited during start-up (pid $p)"
  done
  st=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
  if [ "$st" = idle ]; then
    ready=1
    break
  fi
  sleep 1
done
[ -n "$ready" ] || fail "node $host did not become idle within 60 s (sinfo: ${st:-no answer})"
t_cluster=$(date +%s)

# The array job (4 parts) and the merge after it.
cd "$state/work"
jid=$(sbatch --parsable --array=0-3 --export=ALL,DUSK="$DUSK" \
  "$OLDPWD/deploy/slurm/render-array.sh" "$SCENE" "$state/parts" "${FLAGS[@]}") || fail "sbatch of the array failed"
jid=${jid%%;*}
mid=$(sbatch --parsable --dependency=afterok:"$jid" --export=ALL,DUSK="$DUSK" \
  "$OLDPWD/deploy/slurm/merge.sh" "$state/parts" "$state/final") || fail "sbatch of the merge failed"
mid=${mid%%;*}
cd "$OLDPWD"
echo "tests/slurm.sh: submitted array job $jid (4 tasks) and merge job $mid (afterok:$jid)"
deadline=$(($(date +%s) + TIMEOUT))
while [ -n "$(squeue -h -j "$jid,$mid" -o %i 2>/dev/null)" ]; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "jobs not done within $TIMEOUT s: $(squeue -h -j "$jid,$mid" -o '%i %T %r' | tr '\n' ';')"
  sleep 1
done
states=$(scontrol -o show job "$jid" | grep -o 'JobState=[A-Z]*' | sort | uniq -c | tr -s ' \n' ' ')
mstate=$(scontrol -o show job "$mid" | grep -o 'JobState=[A-Z]*')
[ "$mstate" = JobState=COMPLETED ] || fail "merge job $mid ended $mstate; array tasks:$states"
n_parts=$(ls "$state/parts"/part-*-of-4.exr | wc -l)
[ "$n_parts" = 4 ] || fail "expected 4 parts, found $n_parts"
t_jobs=$(date +%s)

# The same render in one local process, and the comparison.
"$DUSK" render "$SCENE" "${FLAGS[@]}" --out "$state/local" >/dev/null
"$EXR_EQUAL" "$state/local.exr" "$state/final.exr" || fail "the merged EXR differs from the local render"
cmp -s "$state/local.png" "$state/final.png" || fail "the merged PNG differs from the local render"
t_end=$(date +%s)
echo "tests/slurm.sh: PASS: 4-task array + merge bit-identical to the local render" \
  "($((t_end - t0)) s: install $((t_install - t0)) s, cluster start $((t_cluster - t_install)) s," \
  "jobs $((t_jobs - t_cluster)) s, compare $((t_end - t_jobs)) s)"

#!/usr/bin/env bash
# Submits a sharded path-traced render to Slurm: a job array with one task a shard (each
# renders samples A..B of every pixel into a partial EXR), and a merge job that runs once
# every shard succeeded (--dependency=afterok) and writes the one-machine image, bit for bit.
#
#   scripts/slurm/render.sh SCENE SPP SHARDS OUT [RENDER OPTIONS...]
#
# SPP is the full sample count; shards get multiples of 8 samples (as even as they go), so
# SHARDS may be at most ceil(SPP / 8). OUT is the merged image (.exr or .png); the parts go
# to OUT.parts/ beside it (a shared filesystem: every node must see SCENE and OUT's folder).
# RENDER OPTIONS are passed to every shard (e.g. --width 3840 --height 2160 --seed 7).
# Environment: ILLUM (the binary, default `illum` on PATH), SBATCH_ARGS (extra sbatch
# options for both jobs, e.g. "--partition=render --cpus-per-task=32").
# Prints the array's and the merge's job ids.
set -euo pipefail

if [[ $# -lt 4 ]]; then
    sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
fi
scene=$1 spp=$2 shards=$3 out=$4
shift 4
illum=${ILLUM:-illum}
packets=$(((spp + 7) / 8))
if ! [[ $spp =~ ^[0-9]+$ && $shards =~ ^[0-9]+$ ]] || ((shards < 1 || shards > packets)); then
    echo "render.sh: SHARDS must be 1..$packets for $spp spp (shards hold whole packets of 8)" >&2
    exit 2
fi
parts="$out.parts"
mkdir -p "$parts"
# shellcheck disable=SC2206
extra=(${SBATCH_ARGS:-})
q() { printf '%q' "$1"; }
qs() { printf ' %q' "$@"; }

# Task i renders packets [i·P/S, (i+1)·P/S) of eight samples; the last ends at SPP.
cat >"$parts/shard.sh" <<JOB
#!/usr/bin/env bash
set -euo pipefail
i=\$SLURM_ARRAY_TASK_ID
a=\$(( i * $packets / $shards * 8 ))
b=\$(( (i + 1) * $packets / $shards * 8 ))
if (( b > $spp )); then b=$spp; fi
exec $(q "$illum") render $(q "$scene") --mode global --spp $spp --samples "\$a..\$b" -q \\
    -o $(q "$parts")/part-\$i.exr$(qs "$@")
JOB
{
    echo '#!/usr/bin/env bash'
    printf 'exec %s merge' "$(q "$illum")"
    for ((i = 0; i < shards; i++)); do printf ' %s' "$(q "$parts/part-$i.exr")"; done
    printf ' -o %s\n' "$(q "$out")"
} >"$parts/merge.sh"

array=$(sbatch --parsable --array="0-$((shards - 1))" --job-name=illum-shard \
    --output="$parts/shard-%a.log" "${extra[@]}" "$parts/shard.sh")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --job-name=illum-merge \
    --output="$parts/merge.log" "${extra[@]}" "$parts/merge.sh")
echo "$array ${merge%%;*}"

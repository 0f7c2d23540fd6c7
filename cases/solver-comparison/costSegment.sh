#!/bin/sh
# The CPU time per simulated second of both solvers measured side by side: each
# run of ./Allrun continued from its written time T0 for DT (default 0.5, 0.1 s)
# at the same time, diffusionDPMFoam once and diffusionLammpsFoam again and
# again while the DPMFoam segment runs, so that both see the same machine
# (a shared machine's load changes the CPU time of a step by up to 2x)
#
# Usage: ./costSegment.sh [runs] [T0] [DT]; prints each segment's CPU time
cd "${0%/*}" || exit
runs="${1:-runs}"; t0="${2:-0.5}"; dt="${3:-0.1}"
end=$(python3 -c "print($t0 + $dt)")
seg="$runs/segments"
rm -rf "$seg"; mkdir -p "$seg"
for app in diffusionDPMFoam diffusionLammpsFoam
do
    src="$runs/dx3-$app"; dst="$seg/$app"
    [ -d "$src/$t0" ] || { echo "no written time $t0 in $src" 1>&2; exit 1; }
    mkdir "$dst"
    cp -r "$src/constant" "$src/system" "$src/$t0" "$dst/"
    [ "$app" = diffusionLammpsFoam ] && cp "$src/in.lammps" "$src/atoms.data" "$dst/"
    sed -i -e "s/^startFrom .*/startFrom       latestTime;/" \
        -e "s/^endTime .*/endTime         $end;/" \
        -e "s/^writeInterval .*/writeInterval   $dt;/" "$dst/system/controlDict"
done
cpu() { sed -n 's/^ExecutionTime = \([0-9.e+-]*\) s.*/\1/p' "$1" | tail -n 1; }
(cd "$seg/diffusionDPMFoam" && OMP_NUM_THREADS=1 diffusionDPMFoam > log.diffusionDPMFoam 2>&1) &
dpm=$!
i=0
while kill -0 "$dpm" 2>/dev/null
do
    i=$((i + 1)); rm -rf "$seg/lammps$i"; cp -r "$seg/diffusionLammpsFoam" "$seg/lammps$i"
    (cd "$seg/lammps$i" && OMP_NUM_THREADS=1 diffusionLammpsFoam > log.diffusionLammpsFoam 2>&1)
    echo "diffusionLammpsFoam $t0-$end s: CPU $(cpu "$seg/lammps$i/log.diffusionLammpsFoam") s"
done
wait "$dpm"
echo "diffusionDPMFoam $t0-$end s: CPU $(cpu "$seg/diffusionDPMFoam/log.diffusionDPMFoam") s"

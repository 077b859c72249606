#!/usr/bin/env bash
# cli_mem.sh - --mem means what it says: for every shipped-size scene (the
# default scene, the Cornell box, and the teapot, bunny and sponza meshes
# where ../shared has them), every --bvh layout and --bvh-quality, a budget
# of the run's measured peak + 5 % renders the same bits as the planned
# block, a budget under the peak fails with one clear line, a non-zero exit
# and no image; on sponza and the bunny the plan is at most 1.15 x the peak.
set -u
. tests/lib.sh
shared=${GLINT_SHARED:-../shared}
small="--size 32x24 --spp 1 -j 2 -q"
scenes="scenes/default.scn scenes/cornell.scn"
for m in teapot stanford-bunny sponza; do
	f=$shared/meshes/$m.obj
	if [ ! -f "$f" ]; then
		skip "$f: not found (the shared meshes)"
	elif [ "${GLINT_EMULATED:-0}" != 0 ] && [ "$m" != teapot ]; then
		skip "$m: a large build under emulation"
	else
		scenes="$scenes $f"
	fi
done
# MiB to KiB: up (+ the printed rounding) by factor $2, or down
kib_up() { awk -v m="$1" -v f="$2" 'BEGIN { k = (m + 0.005) * 1024 * f; printf "%d", k == int(k) ? k : int(k) + 1 }'; }
kib_down() { awk -v m="$1" -v f="$2" 'BEGIN { printf "%d", (m - 0.005) * 1024 * f }'; }
for s in $scenes; do
	name=$(basename "$s")
	# sponza's automatic camera is outside its walls: any view renders the same
	# bits at any budget, so the warning it prints is the only line kept out
	for set in "fast high" "fast medium" "compact high" "compact medium" "ref high"; do
		set -- $set
		tag="$name --bvh $1 --bvh-quality $2"
		opts="--bvh $1 --bvh-quality $2"
		g $small $opts --stats -o "$tmp/full.ppm" "$s" 2> "$tmp/st"
		peak=$(sed -n 's/^memory used: peak \([0-9.]*\) MiB.*/\1/p' "$tmp/st")
		plan=$(sed -n 's/^memory plan: .*: \([0-9.]*\) MiB; budget.*/\1/p' "$tmp/st")
		if [ -z "$peak" ] || [ -z "$plan" ]; then
			fail "$tag: --stats gives the plan and the peak ($(head -c 300 "$tmp/st"))"
			continue
		fi
		check "$tag: peak $peak MiB within the plan $plan MiB" awk -v a="$peak" -v b="$plan" 'BEGIN { exit !(a <= b) }'
		case $name in sponza.obj|stanford-bunny.obj)
			check "$tag: plan $plan MiB at most 1.15 x the peak $peak MiB" \
				awk -v a="$peak" -v b="$plan" 'BEGIN { exit !(b <= 1.15 * a) }' ;;
		esac
		mem=$(kib_up "$peak" 1.05)K
		g $small $opts --mem "$mem" -o "$tmp/tight.ppm" "$s" 2> "$tmp/err"
		rc=$?
		check "$tag: --mem $mem (peak $peak MiB + 5 %) renders: exit $rc ($(grep -v 'walls close' "$tmp/err" | head -c 300))" [ $rc = 0 ]
		check "$tag: --mem $mem gives the planned block's bits" cmp -s "$tmp/full.ppm" "$tmp/tight.ppm"
		rm -f "$tmp/tight.ppm"
		mem=$(kib_down "$peak" 0.97)K
		g $small $opts --mem "$mem" -o "$tmp/short.ppm" "$s" 2> "$tmp/err"
		rc=$?
		lines=$(grep -cv 'walls close' "$tmp/err")
		check "$tag: --mem $mem (under the peak) fails: exit $rc, one line ($(head -c 300 "$tmp/err"))" \
			eval '[ $rc != 0 ] && [ "$lines" = 1 ] && grep -q "budget\|out of memory\|does not fit" "$tmp/err"'
		check "$tag: --mem $mem writes no image" [ ! -e "$tmp/short.ppm" ]
	done
done
done_tests

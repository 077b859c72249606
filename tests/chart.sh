#!/usr/bin/env bash
# chart.sh - `make chart`: error against render time for every method on one
# scene, as CSV and an SVG log-log chart.
#
#   tests/chart.sh GLINT [SCENE] [SIZE] [REF_SPP]
#
# The reference is a path-traced render at REF_SPP with another seed (so its
# noise is independent of the curves'); its own error is about 1/sqrt(REF_SPP)
# of a 1-spp image's and bounds the lowest error the chart can show.
set -eu
glint=${1:?usage: chart.sh GLINT [SCENE] [SIZE] [REF_SPP]}
scene=${2:-scenes/cornell.scn}
size=${3:-96x96}
ref_spp=${4:-4096}
out=build/chart
mkdir -p "$out"
name=$(basename "$scene" .scn)
ref="$out/$name-ref-$size-$ref_spp.pfm"
if [ ! -f "$ref" ]; then
	echo "reference: path, $ref_spp spp (once; cached as $ref)"
	"$glint" "$scene" --method path --size "$size" --spp "$ref_spp" --seed 7 -q -o "$ref"
fi
csv="$out/$name.csv"
echo "method,spp,seconds,rmse,relmse,mean,mean_ref" > "$csv"
for m in whitted distrib path path-bsdf path-nee light; do
	for spp in 1 4 16 64 256; do
		"$glint" "$scene" --method "$m" --size "$size" --spp "$spp" --stats -q -o "$out/img.pfm" 2> "$out/stats"
		secs=$(sed -n 's/^render: .* passes, \([0-9.]*\) s .*/\1/p' "$out/stats")
		d=$("$glint" diff "$out/img.pfm" "$ref")
		rmse=$(echo "$d" | sed 's/.*rmse=\([^ ]*\).*/\1/')
		rel=$(echo "$d" | sed 's/.*relmse=\([^ ]*\).*/\1/')
		mean=$(echo "$d" | sed 's/.* mean=\([^ ]*\).*/\1/')
		mref=$(echo "$d" | sed 's/.*mean_ref=\([^ ]*\).*/\1/')
		echo "$m,$spp,$secs,$rmse,$rel,$mean,$mref" | tee -a "$csv"
	done
done
python3 tests/chart_svg.py "$csv" "$out/$name.svg" "$name $size: RMSE against a $ref_spp-spp path-traced reference"
echo "wrote $csv and $out/$name.svg"

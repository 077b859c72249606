#!/usr/bin/env bash
# cli_time.sh - --time governs on its own: without --spp a render goes on
# past the scene's spp line until the budget is spent; with --spp it stops at
# whichever comes first.
set -u
. tests/lib.sh

spp_reached() { sed -n 's/^glint: \([0-9]*\) spp reached in.*/\1/p' "$1" | tail -n 1; }

# cornell.scn says spp 16; an 8x8 pass of 16 spp takes milliseconds even
# under an emulator, so a one-second budget goes far past it
g scenes/cornell.scn --size 8x8 --time 1 -q -o "$tmp/a.pfm" 2> "$tmp/a.err"
n=$(spp_reached "$tmp/a.err")
check "--time without --spp goes past the scene's 16 spp (reached ${n:-none})" [ "${n:-0}" -gt 16 ]
check "--time without --spp writes the image" [ -s "$tmp/a.pfm" ]

# with --spp the sample count caps it
g scenes/cornell.scn --size 8x8 --time 30 --spp 4 -q -o "$tmp/b.pfm" 2> "$tmp/b.err"
n=$(spp_reached "$tmp/b.err")
check "--time with --spp 4 stops at 4 spp (reached ${n:-none})" [ "${n:-0}" = 4 ]
# and is the same image as --spp 4 alone (the sampler is the same with and without --time)
g scenes/cornell.scn --size 8x8 --spp 4 --sampler sobol -q -o "$tmp/c.pfm"
check "--time 30 --spp 4 is --spp 4's image" cmp -s "$tmp/b.pfm" "$tmp/c.pfm"
done_tests

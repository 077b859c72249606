#!/usr/bin/env bash
# cli_time.sh - --time governs on its own: without --spp a render goes on
# past the scene's spp line until the budget is spent; with --spp it stops at
# whichever comes first.
set -u
. tests/lib.sh

spp_reached() { sed -n 's/^glint: \([0-9]*\) spp reached in.*/\1/p' "$1" | tail -n 1; }

# cornell.scn says spp 16; an 8x8 pass of 16 spp takes milliseconds natively
# and a few tenths of a second under an emulator, so the budget (1 s, 4 s
# emulated) goes far past it
budget=1; [ "${GLINT_EMULATED:-0}" = 1 ] && budget=4
g scenes/cornell.scn --size 8x8 --time $budget -q -o "$tmp/a.pfm" 2> "$tmp/a.err"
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

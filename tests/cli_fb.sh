#!/usr/bin/env bash
# cli_fb.sh - the framebuffer sink end to end.
#
# Plain files (--fb FILE --fb-geometry) in 16/24/32 bpp, a padded stride, a
# centred and a scaled-down image, each compared pixel by pixel with the PPM
# written by the same run (tests/fb_compare.py recomputes the placement and
# quantization independently); bad geometries and a missing device fail with
# exit 2, one line, and touch nothing. Then a fake /dev/fb0 through the
# LD_PRELOAD shim tests/fbshim.c (native, or under qemu-user with -E):
# RGB/BGR orders, a padded stride, double buffering by panning (the visible
# buffer after the last pan holds the final image), no panning, the pwrite
# fallback, KD_GRAPHICS set and restored, and an 8-bit palette refused.
set -u
. tests/lib.sh
scene=scenes/default.scn
if [ "${GLINT_EMULATED:-0}" = 1 ]; then spp=1; else spp=2; fi
have_py=1
$PY -c 'import sys' 2>/dev/null || have_py=0

cmpfb() { # what fbfile ppm format w h stride [yoff]
	local what=$1; shift
	if [ $have_py = 0 ]; then skip "$what: python3 not found"; return; fi
	if $PY tests/fb_compare.py "$@" > "$tmp/cmp.out"; then pass; else fail "$what: $(cat "$tmp/cmp.out")"; fi
}

# --- plain files ---
#   geometry        format    size   stride  what
while read -r geo fmt w h stride size what; do
	rm -f "$tmp/f.fb"
	if g $scene --size "$size" --spp $spp --quiet --fb "$tmp/f.fb" --fb-geometry "$geo" -o "$tmp/f.ppm" 2> "$tmp/err"; then
		pass
		check "$what: file is stride x height bytes" [ "$(wc -c < "$tmp/f.fb")" = $((stride * h)) ]
		cmpfb "$what" "$tmp/f.fb" "$tmp/f.ppm" "$fmt" "$w" "$h" "$stride"
	else
		fail "$what: glint failed: $(cat "$tmp/err")"
	fi
done <<'LIST'
48x36x16        rgb565   48 36  96   48x36 RGB565, image fills the screen
48x36x24        bgr24    48 36  144  48x36 24-bit BGR bytes
48x36x32        xrgb8888 48 36  192  48x36 XRGB8888
64x50x32:300    xrgb8888 64 50  300  40x30 centred, stride padded to 300
61x41x24:200    bgr24    61 41  200  37x23 centred, odd sizes, padded stride
40x40x16:96     rgb565   40 40  96   96x48 scaled down to fit, padded
30x40x32        xrgb8888 30 40  120  48x36 scaled down, width-limited
LIST

# the screen takes --exposure and --tonemap as the 8-bit files do
rm -f "$tmp/t.fb"
g $scene --size 48x36 --spp $spp --quiet --exposure 2 --tonemap aces --fb "$tmp/t.fb" --fb-geometry 48x36x32 -o "$tmp/t.ppm"
cmpfb "--exposure 2 --tonemap aces on the screen" "$tmp/t.fb" "$tmp/t.ppm" xrgb8888 48 36 192
g $scene --size 48x36 --spp $spp --quiet -o "$tmp/plain.ppm"
check "--exposure 2 --tonemap aces changes the 8-bit image" eval '! cmp -s "$tmp/t.ppm" "$tmp/plain.ppm"'

# a file that already exists and is larger keeps its size; contents replaced
head -c 100000 /dev/zero | tr '\0' '\377' > "$tmp/big.fb"
g $scene --size 20x10 --spp 1 --quiet --fb "$tmp/big.fb" --fb-geometry 20x10x32 -o "$tmp/big.ppm"
check "existing larger file keeps its size" [ "$(wc -c < "$tmp/big.fb")" = 100000 ]
cmpfb "existing file overwritten in place" "$tmp/big.fb" "$tmp/big.ppm" xrgb8888 20 10 80

# bad geometries: exit 2, one line naming the option, no file created
for geo in 640x480 640x480x8 0x10x16 10x10x16:5 axbxc 10x10x32: 20000x10x32 ""; do
	rm -f "$tmp/bad.fb"
	g $scene --size 8x8 --spp 1 --quiet --fb "$tmp/bad.fb" --fb-geometry "$geo" -o "$tmp/bad.ppm" 2> "$tmp/err"
	rc=$?
	if [ $rc = 2 ] && [ "$(wc -l < "$tmp/err")" = 1 ] && grep -q -- "--fb-geometry" "$tmp/err" &&
		[ ! -e "$tmp/bad.fb" ] && [ ! -e "$tmp/bad.ppm" ]; then
		pass
	else
		fail "bad geometry '$geo': exit $rc, stderr: $(cat "$tmp/err")"
	fi
done

# missing device: exit 2 and exactly the one line
g $scene --size 8x8 --spp 1 --quiet --fb "$tmp/nodir/fb0" -o "$tmp/x.ppm" 2> "$tmp/err"
rc=$?
check "missing device: exit 2 (got $rc)" [ $rc = 2 ]
check "missing device: one clear line ($(cat "$tmp/err"))" \
	[ "$(cat "$tmp/err")" = "$tmp/nodir/fb0: cannot open: No such file or directory" ]
# a regular file without geometry is not a device
: > "$tmp/plain"
g $scene --size 8x8 --spp 1 --quiet --fb "$tmp/plain" -o "$tmp/x.ppm" 2> "$tmp/err"
rc=$?
check "plain file without --fb-geometry: exit 2, says so ($(cat "$tmp/err"))" \
	eval '[ $rc = 2 ] && grep -q "not a framebuffer" "$tmp/err" && [ "$(wc -l < "$tmp/err")" = 1 ]'

# --- a fake /dev/fb0 through the LD_PRELOAD shim ---
shim=$GLINT_BUILD/tests/fbshim.so
if [ ! -f "$shim" ]; then
	skip "fbshim.so not built ($shim): run make tests"
	done_tests; exit
fi
if [ -n "$GLINT_EMU" ]; then
	# under qemu-user the guest loader must preload the (target) shim
	gs() { $GLINT_EMU -E LD_PRELOAD="$shim" "$GLINT" "$@"; }
else
	gs() { LD_PRELOAD="$shim" ASAN_OPTIONS=${ASAN_OPTIONS:-}:verify_asan_link_order=0 "$GLINT" "$@"; }
fi
export FBSHIM_FILE="$tmp/dev.fb" FBSHIM_LOG="$tmp/dev.log"

#  format   W  H  stride virt panstep nommap yoffset what
while read -r fmt w h stride virt pan nommap y0 what; do
	rm -f "$FBSHIM_FILE" "$FBSHIM_LOG"
	if FBSHIM_FORMAT=$fmt FBSHIM_W=$w FBSHIM_H=$h FBSHIM_STRIDE=$stride FBSHIM_VIRT=$virt FBSHIM_PANSTEP=$pan \
		FBSHIM_NOMMAP=$nommap FBSHIM_YOFFSET=$y0 \
		gs $scene --size 40x30 --spp 4 --quiet --fb /dev/fb0 -o "$tmp/d.ppm" 2> "$tmp/err"; then
		pass
		# the visible frame: where the last pan left the display, else where it was
		yoff=$(awk -v y=$y0 '$1 == "pan" { y = $2 } END { print y }' "$FBSHIM_LOG" 2> /dev/null || echo $y0)
		if [ "$virt" = 2 ] && [ "$pan" != 0 ] && { [ $y0 = 0 ] || [ $y0 = $h ]; }; then
			check "$what: panned between the two buffers" eval \
				'grep -q "^pan $h\$" "$FBSHIM_LOG" && grep -q "^pan 0\$" "$FBSHIM_LOG"'
		else
			check "$what: never panned" eval '[ ! -f "$FBSHIM_LOG" ] || ! grep -q "^pan" "$FBSHIM_LOG"'
		fi
		cmpfb "shim $what" "$FBSHIM_FILE" "$tmp/d.ppm" "$fmt" "$w" "$h" "$stride" "$yoff"
	else
		fail "shim $what: glint failed: $(cat "$tmp/err")"
	fi
done <<'LIST'
xrgb8888 64 48 256 1 1 0 0  XRGB8888 single buffer
xbgr8888 50 40 256 1 1 0 0  XBGR8888 padded stride (BGR order)
rgb565   48 36 96  2 1 0 0  RGB565 double-buffered (panning)
xrgb8888 48 36 192 2 1 0 36 XRGB8888 double-buffered, second frame shown first
bgr565   48 36 100 2 0 0 0  BGR565 two screens but no panning
xrgb8888 48 36 192 2 1 0 17 XRGB8888 at yoffset 17: single buffer there
bgr24    45 35 140 1 1 1 0  24-bit BGR through pwrite (mmap refused)
rgb24    40 30 120 2 1 1 0  24-bit RGB double-buffered through pwrite
LIST

# 8-bit palette: refused with the format named
rm -f "$FBSHIM_FILE"
FBSHIM_FORMAT=pal8 gs $scene --size 8x8 --spp 1 --quiet --fb /dev/fb0 -o "$tmp/p.ppm" 2> "$tmp/err"
rc=$?
check "8-bit palette refused: exit 2 and '/dev/fb0: unsupported pixel format: 8 bpp' ($(cat "$tmp/err"))" \
	eval '[ $rc = 2 ] && [ "$(cat "$tmp/err")" = "/dev/fb0: unsupported pixel format: 8 bpp" ]'

# KD_GRAPHICS: set while rendering and restored after, when asked for
if g --help 2>/dev/null | grep -q -- '--fb-console'; then
	rm -f "$FBSHIM_LOG"
	gs $scene --size 16x12 --spp 1 --quiet --fb /dev/fb0 --fb-console -o "$tmp/k.ppm" 2> "$tmp/err"
	check "console switched to graphics and back" eval \
		'[ "$(tr "\n" " " < "$FBSHIM_LOG" | grep -o "kd [0-9]" | tr "\n" " ")" = "kd 1 kd 0 " ]'
else
	skip "glint has no --fb-console flag: KD_GRAPHICS not exercised end to end"
fi
done_tests

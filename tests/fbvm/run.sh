#!/usr/bin/env bash
# run.sh - `make test-fb-vm`: glint on a real kernel's framebuffer.
#
# Boots a Debian kernel (apt-get download, cached in build/fbvm) under
# qemu-system-x86_64 with the standard (bochs) VGA and the kernel's VESA
# framebuffer (vga=MODE), from a tiny initramfs: a static C init
# (tests/fbvm/init.c), a static glint and a scene. The init runs glint on
# /dev/fb0; QEMU's monitor `screendump` then captures the screen, and it is
# compared pixel by pixel with the same binary's PPM render of the scene
# (centred on the screen, border black). Modes: VESA 24-bit and 16-bit
# (RGB565), and the bochs-display device through the bochs DRM driver's fbdev
# emulation with a double-height buffer, where glint pans between frames.
# Installs qemu-system-x86 with apt-get when it is missing (root only).
# Ends with "T passed=N failed=N skipped=N" like every test.
set -u
cd "$(dirname "$0")/../.."
root=$PWD
cache=$root/build/fbvm
mkdir -p "$cache"
t_pass=0 t_fail=0 t_skip=0
pass() { t_pass=$((t_pass + 1)); }
fail() { t_fail=$((t_fail + 1)); echo "FAIL $*"; }
skip() { t_skip=$((t_skip + 1)); echo "SKIP $*"; }
finish() { echo "T passed=$t_pass failed=$t_fail skipped=$t_skip"; [ "$t_fail" = 0 ]; exit; }
have() { command -v "$1" >/dev/null 2>&1; }

if ! have qemu-system-x86_64; then
	if [ "$(id -u)" = 0 ] && have apt-get; then
		echo "installing qemu-system-x86 (apt-get)"
		DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends qemu-system-x86 \
			> "$cache/apt.log" 2>&1 || { apt-get update > /dev/null 2>&1 &&
			DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends qemu-system-x86 \
				> "$cache/apt.log" 2>&1; }
	fi
	have qemu-system-x86_64 || { skip "qemu-system-x86_64 not installed (apt-get install qemu-system-x86)"; finish; }
fi
for tool in python3 gcc dpkg-deb; do
	have $tool || { skip "$tool not found"; finish; }
done

# the kernel the package linux-image-amd64 points at, downloaded once, and
# the modules the bochs DRM driver needs (in load order, tests/fbvm/moddeps.py)
kdir=$(ls -d "$cache"/kernel-*-amd64 2> /dev/null | head -n 1)
if [ -z "$kdir" ] || [ ! -f "$kdir/vmlinuz" ] || [ ! -f "$kdir/bochs.list" ]; then
	pkg=$(apt-cache depends linux-image-amd64 2> /dev/null | awk '/Depends: linux-image-[0-9]/ { print $2; exit }')
	if [ -z "$pkg" ]; then
		apt-get update > /dev/null 2>&1
		pkg=$(apt-cache depends linux-image-amd64 2> /dev/null | awk '/Depends: linux-image-[0-9]/ { print $2; exit }')
	fi
	[ -n "$pkg" ] || { skip "no Debian kernel package found (apt-cache depends linux-image-amd64)"; finish; }
	(cd "$cache" && apt-get download "$pkg" > "$cache/download.log" 2>&1)
	deb=$(ls "$cache"/"$pkg"_*.deb 2> /dev/null | head -n 1)
	[ -n "$deb" ] || { skip "apt-get download $pkg failed: $(tail -n 1 "$cache/download.log")"; finish; }
	kdir=$cache/kernel-${pkg#linux-image-}
	rm -rf "$cache/k" "$kdir" && mkdir -p "$cache/k" "$kdir" && dpkg-deb -x "$deb" "$cache/k" &&
		cp "$cache"/k/boot/vmlinuz-* "$kdir/vmlinuz" || { fail "cannot unpack $deb"; finish; }
	python3 tests/fbvm/moddeps.py "$cache/k/lib/modules" bochs drm_kms_helper=drm_fbdev_overalloc=200 \
		> "$cache/deps.txt" || { fail "bochs module dependencies"; finish; }
	i=0
	while read -r path params; do
		cp "$path" "$kdir/m$i.ko" && echo "/m$i.ko $params" >> "$kdir/bochs.list"
		i=$((i + 1))
	done < "$cache/deps.txt"
	rm -rf "$cache/k" "$deb" "$cache/deps.txt"
fi
kernel=$kdir/vmlinuz
echo "kernel: $(basename "$kdir")"

# static glint and init
make -s -j2 BUILD=build/fbvm/static LDFLAGS=-static build/fbvm/static/glint || { fail "static glint build"; finish; }
gcc -std=c11 -O2 -Wall -static -o "$cache/init" tests/fbvm/init.c || { fail "init build"; finish; }
glint=$cache/static/glint
scene=scenes/default.scn
size=320x200
printf '%s\n' --size $size --spp 2 --quiet -j 1 -o /tmp/x.ppm > "$cache/args"
base=(init="$cache/init:755" glint="$glint:755" scene.scn="$scene" args="$cache/args")
mods=(modules="$kdir/bochs.list")
for m in "$kdir"/m*.ko; do mods+=("$(basename "$m")=$m"); done
python3 tests/fbvm/mkcpio.py "$cache/initrd.gz" "${base[@]}" &&
	python3 tests/fbvm/mkcpio.py "$cache/initrd-bochs.gz" "${base[@]}" "${mods[@]}" || { fail "initramfs"; finish; }
"$glint" $scene --size $size --spp 2 --quiet -j 1 -o "$cache/ref.ppm" || { fail "host render"; finish; }

# mode: a VESA mode number (vesafb on the standard VGA), or bochs (the
# bochs-display device, DRM fbdev emulation with a double-height buffer so
# glint pans between two frames)
while read -r mode what; do
	run=$cache/run-$mode
	mkdir -p "$run"
	start=$(date +%s)
	if [ "$mode" = bochs ]; then
		dev=(-vga none -device bochs-display) initrd=$cache/initrd-bochs.gz append=""
	else
		dev=(-vga std) initrd=$cache/initrd.gz append="vga=$mode"
	fi
	python3 tests/fbvm/vm.py "$run" 300 qemu-system-x86_64 -M pc -cpu max -m 512 "${dev[@]}" -display none \
		-no-reboot -kernel "$kernel" -initrd "$initrd" \
		-append "console=ttyS0 $append loglevel=3 panic=-1" > "$run/vm.out" 2>&1
	echo "$what: boot + render + screendump in $(( $(date +%s) - start )) s"
	cat "$run/vm.out"
	info=$(grep '^GLINT-FB-INFO' "$run/vm.out" | head -n 1)
	if ! grep -q '^GLINT-FB-RC 0' "$run/vm.out" || [ ! -s "$run/screen.ppm" ] || [ -z "$info" ]; then
		fail "$what: glint did not run on /dev/fb0 (see $run/vm.out)"
		continue
	fi
	pass
	if python3 - "$run/screen.ppm" "$cache/ref.ppm" $info > "$run/cmp.out" <<'PY'; then pass; else fail "$what: $(cat "$run/cmp.out")"; fi
import sys
sys.path.insert(0, "tests")
from fb_compare import read_ppm
shot, ref = sys.argv[1], sys.argv[2]
xres, yres, bpp, stride = (int(v) for v in sys.argv[4:8])
lens = [int(sys.argv[9]), int(sys.argv[11]), int(sys.argv[13])]
sw, sh, spix = read_ppm(shot)
iw, ih, ipix = read_ppm(ref)
assert (sw, sh) == (xres, yres), "screendump %dx%d, fb %dx%d" % (sw, sh, xres, yres)
ox, oy = (xres - iw) // 2, (yres - ih) // 2
bad, worst = 0, 0
for y in range(yres):
    for x in range(xres):
        got = spix[3 * (xres * y + x):3 * (xres * y + x) + 3]
        inside = 0 <= x - ox < iw and 0 <= y - oy < ih
        want = ipix[3 * (iw * (y - oy) + x - ox):][:3] if inside else b"\0\0\0"
        for g, w, n in zip(got, want, lens):
            # the screen holds w rounded to n bits; QEMU widens it back to 8
            tol = 0 if n == 8 else (255 + (1 << n) - 2) // ((1 << n) - 1)
            d = abs(g - w)
            worst = max(worst, d)
            if d > tol:
                bad += 1
if bad:
    print("%d channel values off (worst %d) in the %dx%d screendump" % (bad, worst, xres, yres))
    sys.exit(1)
print("screendump matches: %dx%d at +%d+%d on %dx%dx%d, worst difference %d" % (iw, ih, ox, oy, xres, yres, bpp, worst))
PY
	cat "$run/cmp.out"
	if [ "$mode" = bochs ]; then
		read -r _ yoff vyres < <(grep '^GLINT-FB-AFTER' "$run/vm.out")
		set -- $info
		if [ "${vyres:-0}" -ge $(($3 * 2)) ] && [ "${yoff:-0}" -gt 0 ]; then pass
		else fail "$what: display not left on the second buffer (yoffset ${yoff:-?}, yres_virtual ${vyres:-?})"; fi
	fi
done <<'LIST'
0x318 1024x768 24-bit VESA
0x317 1024x768 RGB565 VESA
bochs bochs-display DRM fbdev, double-buffered
LIST
finish

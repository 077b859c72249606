#!/usr/bin/env bash
# run.sh - `make test-fb-vm`: glint on a real kernel's framebuffer.
#
# Boots Debian kernels (apt-get download, cached in build/fbvm) under
# qemu-system from a tiny initramfs: a static C init (tests/fbvm/init.c), a
# static glint and a scene. The init runs glint on /dev/fb0; QEMU's monitor
# `screendump` then captures the screen, and it is compared pixel by pixel
# with the same binary's PPM render of the scene (centred on the screen,
# border black). Screens:
#   x86_64, standard VGA, the kernel's VESA framebuffer: 24-bit and RGB565;
#   x86_64 and aarch64 (virt), bochs-display through the bochs DRM driver's
#     fbdev emulation with a double-height buffer, where glint pans between
#     frames (checked: the display is left on the second frame).
# Installs qemu-system-x86 / qemu-system-arm with apt-get when missing (root
# only). The arm64 kernel is fetched with a private apt state under
# build/fbvm/apt-arm64, leaving the system's apt configuration alone.
# Ends with "T passed=N failed=N skipped=N" like every test.
set -u
cd "$(dirname "$0")/../.."
cache=$PWD/build/fbvm
mkdir -p "$cache"
t_pass=0 t_fail=0 t_skip=0
pass() { t_pass=$((t_pass + 1)); }
fail() { t_fail=$((t_fail + 1)); echo "FAIL $*"; }
skip() { t_skip=$((t_skip + 1)); echo "SKIP $*"; }
finish() { echo "T passed=$t_pass failed=$t_fail skipped=$t_skip"; [ "$t_fail" = 0 ]; exit; }
have() { command -v "$1" > /dev/null 2>&1; }
for tool in python3 gcc dpkg-deb apt-get; do
	have $tool || { skip "$tool not found"; finish; }
done

need_qemu() { # binary package
	have "$1" && return 0
	if [ "$(id -u)" = 0 ]; then
		echo "installing $2 (apt-get)"
		DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "$2" > "$cache/apt-$2.log" 2>&1 ||
			{ apt-get update > /dev/null 2>&1 &&
				DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "$2" > "$cache/apt-$2.log" 2>&1; }
	fi
	have "$1"
}

# kernel ARCH: the image linux-image-ARCH points at and the bochs DRM modules
# (load order from tests/fbvm/moddeps.py), downloaded once into $kdir.
kernel() {
	local arch=$1 apt=() pkg deb i path params
	kdir=$(ls -d "$cache"/kernel-*-"$arch" 2> /dev/null | head -n 1)
	[ -n "$kdir" ] && [ -f "$kdir/vmlinuz" ] && [ -f "$kdir/bochs.list" ] && return 0
	if [ "$arch" != "$(dpkg --print-architecture)" ]; then
		local st=$cache/apt-$arch
		mkdir -p "$st/lists/partial" "$st/cache/archives/partial"
		apt=(-o Dir::State::Lists="$st/lists" -o Dir::Cache="$st/cache" -o APT::Architecture="$arch"
			-o APT::Architectures::="$arch")
		apt-get "${apt[@]}" update > "$cache/apt-$arch.log" 2>&1
	fi
	pkg=$(apt-cache "${apt[@]}" depends linux-image-"$arch" 2> /dev/null | awk '/Depends: linux-image-[0-9]/ { print $2; exit }')
	if [ -z "$pkg" ] && [ ${#apt[@]} = 0 ]; then
		apt-get update > /dev/null 2>&1
		pkg=$(apt-cache depends linux-image-"$arch" 2> /dev/null | awk '/Depends: linux-image-[0-9]/ { print $2; exit }')
	fi
	[ -n "$pkg" ] || { echo "no Debian kernel package for $arch"; return 1; }
	(cd "$cache" && apt-get "${apt[@]}" download "$pkg" > "$cache/download-$arch.log" 2>&1)
	deb=$(ls "$cache"/"$pkg"_*.deb 2> /dev/null | head -n 1)
	[ -n "$deb" ] || { echo "apt-get download $pkg failed: $(tail -n 1 "$cache/download-$arch.log")"; return 1; }
	kdir=$cache/kernel-${pkg#linux-image-}
	rm -rf "$cache/k" "$kdir" && mkdir -p "$cache/k" "$kdir" && dpkg-deb -x "$deb" "$cache/k" &&
		cp "$cache"/k/boot/vmlinuz-* "$kdir/vmlinuz" || { echo "cannot unpack $deb"; return 1; }
	python3 tests/fbvm/moddeps.py "$cache/k/lib/modules" bochs drm_kms_helper=drm_fbdev_overalloc=200 \
		> "$cache/deps.txt" || { echo "bochs module dependencies"; return 1; }
	i=0
	while read -r path params; do
		cp "$path" "$kdir/m$i.ko" && echo "/m$i.ko $params" >> "$kdir/bochs.list"
		i=$((i + 1))
	done < "$cache/deps.txt"
	rm -rf "$cache/k" "$deb" "$cache/deps.txt"
}

scene=scenes/default.scn
size=320x200
args=(--size $size --spp 2 --quiet -j 1)

# prepare ARCH CROSS EMU SIMD: static glint and init, initramfs images,
# reference. x86_64 builds SIMD=sse: the host's native build may use AVX-512,
# which QEMU's emulated CPU (-cpu max under TCG) does not have.
prepare() {
	local arch=$1 cross=$2 emu=$3 simd=$4 dir=$cache/$1
	local bin=$dir/build${simd:+-$simd}   # its own folder: make does not track flags
	mkdir -p "$dir"
	make -s -j2 CROSS_COMPILE="$cross" ${simd:+SIMD=$simd} BUILD="$bin" LDFLAGS=-static "$bin/glint" ||
		{ echo "static glint build"; return 1; }
	"${cross}gcc" -std=c11 -O2 -Wall -static -o "$dir/init" tests/fbvm/init.c || { echo "init build"; return 1; }
	printf '%s\n' "${args[@]}" -o /tmp/x.ppm > "$dir/args"
	local base=(init="$dir/init:755" glint="$bin/glint:755" scene.scn="$scene" args="$dir/args")
	local mods=(modules="$kdir/bochs.list")
	for m in "$kdir"/m*.ko; do mods+=("$(basename "$m")=$m"); done
	python3 tests/fbvm/mkcpio.py "$dir/initrd.gz" "${base[@]}" &&
		python3 tests/fbvm/mkcpio.py "$dir/initrd-bochs.gz" "${base[@]}" "${mods[@]}" || { echo "initramfs"; return 1; }
	$emu "$bin/glint" $scene "${args[@]}" -o "$dir/ref.ppm" || { echo "host render"; return 1; }
}

# boot ARCH MODE WHAT: one VM run and its checks
boot() {
	local arch=$1 mode=$2 what=$3 dir=$cache/$1 run=$cache/$1/run-$2 qemu dev initrd append
	mkdir -p "$run"
	if [ "$arch" = amd64 ]; then
		qemu=(qemu-system-x86_64 -M pc -cpu max) append="console=ttyS0"
		if [ "$mode" = bochs ]; then dev=(-vga none -device bochs-display)
		else dev=(-vga std) append="$append vga=$mode"; fi
	else
		qemu=(qemu-system-aarch64 -M virt -cpu cortex-a53) append="console=ttyAMA0" dev=(-device bochs-display)
	fi
	initrd=$dir/initrd.gz
	[ "$mode" = bochs ] && initrd=$dir/initrd-bochs.gz
	local start=$(date +%s)
	python3 tests/fbvm/vm.py "$run" 400 "${qemu[@]}" -m 512 "${dev[@]}" -display none -no-reboot \
		-kernel "$kdir/vmlinuz" -initrd "$initrd" -append "$append loglevel=3 panic=-1" > "$run/vm.out" 2>&1
	echo "$what: boot + render + screendump in $(($(date +%s) - start)) s"
	cat "$run/vm.out"
	local info
	info=$(grep '^GLINT-FB-INFO' "$run/vm.out" | head -n 1)
	if ! grep -q '^GLINT-FB-RC 0' "$run/vm.out" || [ ! -s "$run/screen.ppm" ] || [ -z "$info" ]; then
		fail "$what: glint did not run on /dev/fb0 (see $run/vm.out)"
		return
	fi
	pass
	if python3 - "$run/screen.ppm" "$dir/ref.ppm" $info > "$run/cmp.out" <<'PY'; then pass; else fail "$what: $(cat "$run/cmp.out")"; fi
import sys
sys.path.insert(0, "tests")
from imgcmp import read_ppm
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
		local yoff vyres
		read -r _ yoff vyres < <(grep '^GLINT-FB-AFTER' "$run/vm.out")
		set -- $info
		if [ "${vyres:-0}" -ge $(($3 * 2)) ] && [ "${yoff:-0}" -gt 0 ]; then pass
		else fail "$what: display not left on the second frame (yoffset ${yoff:-?}, yres_virtual ${vyres:-?})"; fi
	fi
}

if need_qemu qemu-system-x86_64 qemu-system-x86; then
	# a kernel that cannot be fetched is outside the project: skip, not fail
	if ! msg=$(kernel amd64); then
		skip "x86_64 VM: no kernel to boot: $msg"
	elif kernel amd64 && msg=$(prepare amd64 "" "" sse); then
		echo "kernel: $(basename "$kdir")"
		boot amd64 0x318 "x86_64 1024x768 24-bit VESA"
		boot amd64 0x317 "x86_64 1024x768 RGB565 VESA"
		boot amd64 bochs "x86_64 bochs-display DRM fbdev, double-buffered"
	else
		fail "x86_64 VM setup: $msg"
	fi
else
	skip "qemu-system-x86_64 not installed (apt-get install qemu-system-x86)"
fi
if ! have aarch64-linux-gnu-gcc || ! have qemu-aarch64; then
	skip "aarch64 VM: needs aarch64-linux-gnu-gcc and qemu-aarch64 (for the reference render)"
elif need_qemu qemu-system-aarch64 qemu-system-arm; then
	if ! msg=$(kernel arm64); then
		skip "aarch64 VM: no kernel to boot: $msg"
	elif kernel arm64 && msg=$(prepare arm64 aarch64-linux-gnu- qemu-aarch64 ""); then
		echo "kernel: $(basename "$kdir")"
		boot arm64 bochs "aarch64 virt bochs-display DRM fbdev, double-buffered"
	else
		fail "aarch64 VM setup: $msg"
	fi
else
	skip "qemu-system-aarch64 not installed (apt-get install qemu-system-arm)"
fi
finish

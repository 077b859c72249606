#!/usr/bin/env bash
# cli_output.sh - the output file is replaced whole or not at all.
#
# An interrupt before the first whole pass writes nothing and keeps the old
# image byte for byte (exit 130, says so); one after a pass writes exactly
# the image of the passes done (equal to a direct render of that many spp).
# A symlink planted where the old PATH.tmp.PID temporary went is not
# followed. A temporary left by SIGKILL is recognised and removed by the
# next run writing the same path, and nothing else is: not a live writer's,
# not another target's, not a look-alike name, not a symlink. Writes that
# fail midway (ulimit -f, i.e. EFBIG; ENOSPC and EIO through the LD_PRELOAD
# shim tests/ioshim.c) exit 1 with one line naming the file and the error,
# keep the old file byte for byte and leave no temporary. A framebuffer
# that takes no writes (/dev/full) is an error too.
set -u
. tests/lib.sh
scene=scenes/default.scn

# temporaries in folder $1: glint's pattern, or the old one
temps() { ls -A "$1" | grep -E '^\..*\.glint-|\.tmp\.' ; }

# waits until glint (pid $1) has its SIGINT handler, i.e. is rendering:
# /proc tells natively; under qemu-user (whose own handlers show there) a
# generous sleep stands in
wait_rendering() {
	if [ "${GLINT_EMULATED:-0}" = 1 ] || [ ! -r /proc/$1/status ]; then sleep 4; return; fi
	local i mask
	for i in $(seq 200); do
		mask=$(awk '/^SigCgt:/ { print $2 }' /proc/$1/status 2> /dev/null)
		[ -n "$mask" ] && (( 0x$mask & 2 )) && return 0
		sleep 0.05
	done
}

# runs glint in the background (exec: the signal must reach glint itself),
# sends signal $1 after $2 seconds of rendering, waits (SIGKILL after 60 s
# should it not stop); rc in $rc, stderr in $tmp/int.err
interrupt_run() {
	local sig=$1 after=$2; shift 2
	(exec $GLINT_EMU "$GLINT" "$@" 2> "$tmp/int.err") &
	local pid=$!
	wait_rendering $pid
	sleep "$after"
	kill -$sig $pid
	# the watchdog ends itself once glint is gone (it must not outlive the
	# script holding its stdout)
	(for i in $(seq 600); do kill -0 $pid 2> /dev/null || exit 0; sleep 0.1; done
	 kill -KILL $pid) > /dev/null 2>&1 &
	local dog=$!
	wait $pid
	rc=$?
	wait $dog
}

# --- interrupts ---
# A first pass that takes many seconds, the same work on every machine:
# the camera inside a closed mirror, every camera ray bouncing --depth times
mkdir "$tmp/int"
cat > "$tmp/hall.scn" <<'SCN'
camera eye 0 0 0 look 0 0 -1 fov 60
material mirror mirror 1 1 1
light point 0 0.5 0 10
sphere 0 0 0 10 mirror
SCN
if [ "${GLINT_EMULATED:-0}" = 1 ]; then hall=400x300; else hall=800x600; fi   # 96M rays natively
g $scene --size 40x30 --spp 2 --quiet -o "$tmp/int/good.pfm"
cp "$tmp/int/good.pfm" "$tmp/ref.pfm"
interrupt_run INT 0.2 "$tmp/hall.scn" --method whitted --depth 200 --size $hall --spp 1 -j 2 --quiet \
	-o "$tmp/int/good.pfm"
check "SIGINT in the first pass: exit 130 (got $rc)" [ "$rc" = 130 ]
check "SIGINT in the first pass: the old image is kept byte for byte" cmp -s "$tmp/int/good.pfm" "$tmp/ref.pfm"
check "SIGINT in the first pass: says nothing was written ($(cat "$tmp/int.err"))" \
	grep -q "interrupted before the first whole pass; nothing written, .*good.pfm left as it was" "$tmp/int.err"
check "SIGINT in the first pass: one line" [ "$(wc -l < "$tmp/int.err")" = 1 ]
check "SIGINT in the first pass: no temporary" [ -z "$(temps "$tmp/int")" ]
interrupt_run TERM 0.2 "$tmp/hall.scn" --method whitted --depth 200 --size $hall --spp 1 -j 2 --quiet \
	-o "$tmp/int/new.ppm"
check "SIGTERM in the first pass: exit 130, no file created (rc $rc)" \
	eval '[ "$rc" = 130 ] && [ ! -e "$tmp/int/new.ppm" ] && [ -z "$(temps "$tmp/int")" ]'

# after whole passes: the image of exactly the passes done
interrupt_run INT 1 $scene --size 40x30 --spp 1000000 --sampler sobol -j 2 --quiet -o "$tmp/int/good.pfm"
n=$(sed -n 's/^glint: interrupted after \([0-9]*\) spp; wrote .*good\.pfm$/\1/p' "$tmp/int.err")
check "SIGINT after passes: exit 130 (got $rc)" [ "$rc" = 130 ]
if [ -n "$n" ] && [ "$n" -ge 1 ]; then
	pass
	g $scene --size 40x30 --spp "$n" --sampler sobol -j 1 --quiet -o "$tmp/direct.pfm"
	check "SIGINT after $n spp wrote the $n-spp image" cmp -s "$tmp/int/good.pfm" "$tmp/direct.pfm"
else
	fail "SIGINT after passes: no 'interrupted after N spp; wrote' line: $(cat "$tmp/int.err")"
fi
check "SIGINT after passes: no temporary" [ -z "$(temps "$tmp/int")" ]

# a time budget never cuts the first pass (that would leave no image): a
# budget far shorter than one pass gives exactly the 1-spp image
g $scene --size 320x240 --spp 100000 --time 0.001 --sampler sobol --quiet -o "$tmp/t.pfm" 2> "$tmp/t.err"
n=$(sed -n 's/^glint: \([0-9]*\) spp reached.*/\1/p' "$tmp/t.err")
if [ -n "$n" ] && [ "$n" -ge 1 ]; then
	g $scene --size 320x240 --spp "$n" --sampler sobol --quiet -o "$tmp/d.pfm"
	check "--time 0.001 gives the whole $n-spp image" cmp -s "$tmp/t.pfm" "$tmp/d.pfm"
else
	fail "--time 0.001: no 'N spp reached' line: $(cat "$tmp/t.err")"
fi

# --- temporaries ---
mkdir "$tmp/sym"
echo "precious" > "$tmp/sym/victim.txt"
# the old name, for this glint's pid (exec keeps the subshell's pid)
(ln -s victim.txt "$tmp/sym/out.ppm.tmp.$BASHPID"; exec $GLINT_EMU "$GLINT" $scene --size 16x12 --spp 1 --quiet \
	-o "$tmp/sym/out.ppm")
check "a symlink at the old temporary's name is not followed" [ "$(cat "$tmp/sym/victim.txt")" = precious ]
check "the image is written beside it" [ "$(head -c 2 "$tmp/sym/out.ppm")" = P6 ]

# the mode: a new file gets 0666 less the umask, a rewritten one keeps its own
mkdir "$tmp/mode"
(umask 027; exec $GLINT_EMU "$GLINT" $scene --size 8x6 --spp 1 --quiet -o "$tmp/mode/a.ppm")
chmod 600 "$tmp/mode/a.ppm"
(umask 027; exec $GLINT_EMU "$GLINT" $scene --size 8x6 --spp 1 --quiet -o "$tmp/mode/b.ppm")
g $scene --size 8x6 --spp 1 --quiet -o "$tmp/mode/a.ppm"
check "a rewritten file keeps its mode 600 ($(stat -c %a "$tmp/mode/a.ppm"))" [ "$(stat -c %a "$tmp/mode/a.ppm")" = 600 ]
check "a new file is 0666 less the umask 027 ($(stat -c %a "$tmp/mode/b.ppm"))" \
	[ "$(stat -c %a "$tmp/mode/b.ppm")" = 640 ]

# SIGKILL while writing (the shim holds the first write): the temporary stays,
# named so the next run writing that path recognises it and removes it.
# gio runs glint with the shim (the guest's loader preloads it under
# qemu-user, which passes the IOSHIM_* variables on); io VAR=VALUE ARGS...
# does that with one setting
ioshim=$GLINT_BUILD/tests/ioshim.so
if [ -n "$GLINT_EMU" ]; then
	gio() { $GLINT_EMU -E LD_PRELOAD="$ioshim" "$GLINT" "$@"; }
else
	gio() { LD_PRELOAD="$ioshim" ASAN_OPTIONS=${ASAN_OPTIONS:-}:verify_asan_link_order=0 "$GLINT" "$@"; }
fi
io() { local kv=$1; shift; (export "$kv"; gio "$@"); }
mkdir "$tmp/kill"
if [ ! -f "$ioshim" ]; then
	skip "ioshim.so not built ($ioshim): run make tests"
else
	if [ -n "$GLINT_EMU" ]; then
		(export IOSHIM_HANG=1; exec $GLINT_EMU -E LD_PRELOAD="$ioshim" "$GLINT" $scene --size 16x12 --spp 1 \
			--quiet -o "$tmp/kill/out.ppm") &
	else
		(export LD_PRELOAD="$ioshim" IOSHIM_HANG=1 ASAN_OPTIONS=${ASAN_OPTIONS:-}:verify_asan_link_order=0
		 exec "$GLINT" $scene --size 16x12 --spp 1 --quiet -o "$tmp/kill/out.ppm") &
	fi
	pid=$!
	for i in $(seq 300); do [ -n "$(temps "$tmp/kill")" ] && break; sleep 0.05; done
	sleep 0.2
	kill -KILL $pid
	wait $pid 2> /dev/null
	left=$(temps "$tmp/kill")
	check "SIGKILL mid-write leaves one temporary .out.ppm.glint-PID-XXXXXX ($left)" \
		eval '[ "$(echo "$left" | wc -l)" = 1 ] && echo "$left" | grep -qE "^\.out\.ppm\.glint-[0-9]+-[A-Za-z0-9]{6}$"'
	dead=$(echo "$left" | sed -n 's/^\.out\.ppm\.glint-\([0-9]*\)-.*/\1/p')
	# neighbours that must survive the cleaning
	echo live > "$tmp/kill/.out.ppm.glint-$$-abcdef"          # a writer that still runs (this shell)
	echo other > "$tmp/kill/.other.ppm.glint-$dead-abcdef"    # another target's
	echo look > "$tmp/kill/.out.ppm.glint-notes"              # not the pattern
	echo look > "$tmp/kill/.out.ppm.glint-$dead-abcdefg"      # one character too many
	echo look > "$tmp/kill/out.ppm.glint-$dead-abcdef"        # no leading dot
	echo precious > "$tmp/kill/victim.txt"
	ln -s victim.txt "$tmp/kill/.out.ppm.glint-$dead-zzzzzz"  # the pattern, but a symlink
	g $scene --size 16x12 --spp 1 --quiet -o "$tmp/kill/out.ppm"
	check "the next run writes the image" [ "$(head -c 2 "$tmp/kill/out.ppm")" = P6 ]
	check "the next run removed the dead writer's temporary" [ ! -e "$tmp/kill/$left" ]
	for f in ".out.ppm.glint-$$-abcdef" ".other.ppm.glint-$dead-abcdef" .out.ppm.glint-notes \
		".out.ppm.glint-$dead-abcdefg" "out.ppm.glint-$dead-abcdef" victim.txt; do
		check "the cleaning kept $f" [ -f "$tmp/kill/$f" ]
	done
	check "the cleaning kept the symlink and its target" \
		eval '[ -L "$tmp/kill/.out.ppm.glint-$dead-zzzzzz" ] && [ "$(cat "$tmp/kill/victim.txt")" = precious ]'
fi

# --- writes that fail midway ---
mkdir "$tmp/fail"
g $scene --size 64x48 --spp 1 --quiet -o "$tmp/fail/good.pfm"
cp "$tmp/fail/good.pfm" "$tmp/ref.pfm"
# expect_write_fail WHAT PATTERN CMD...: exit 1, one line, old file intact, no temporary
expect_write_fail() {
	local what=$1 pat=$2; shift 2
	"$@" > /dev/null 2> "$tmp/err"
	local rc=$?
	check "$what: exit 1 (got $rc)" [ "$rc" = 1 ]
	check "$what: one line '$(cat "$tmp/err")'" \
		eval '[ "$(wc -l < "$tmp/err")" = 1 ] && grep -qE -- "$pat" "$tmp/err"'
	check "$what: the old file is kept byte for byte" cmp -s "$tmp/fail/good.pfm" "$tmp/ref.pfm"
	check "$what: no temporary left" [ -z "$(temps "$tmp/fail")" ]
}
limited() { (ulimit -f 16; exec $GLINT_EMU "$GLINT" "$@"); }   # 16 blocks of 512 bytes
expect_write_fail "ulimit -f (EFBIG)" "good\.pfm: write failed: File too large" \
	limited $scene --size 64x48 --spp 2 --quiet -o "$tmp/fail/good.pfm"
if [ -f "$ioshim" ]; then
	expect_write_fail "ENOSPC after 20000 bytes" "good\.pfm: write failed: No space left on device" \
		io IOSHIM_BYTES=20000 $scene --size 64x48 --spp 2 --quiet \
		-o "$tmp/fail/good.pfm"
	expect_write_fail "EIO on the first write" "good\.pfm: write failed: Input/output error" \
		io IOSHIM_ERRNO=EIO $scene --size 64x48 --spp 2 --quiet \
		-o "$tmp/fail/good.pfm"
	expect_write_fail "EIO from fsync" "good\.pfm: write failed: Input/output error" \
		io IOSHIM_FSYNC=EIO $scene --size 64x48 --spp 2 --quiet \
		-o "$tmp/fail/good.pfm"
	# the shim itself: with room for the whole image the write succeeds
	io IOSHIM_BYTES=100000000 $scene --size 64x48 --spp 2 --quiet \
		-o "$tmp/fail/good.pfm"
	check "through the shim with room to spare the image is written" \
		eval '[ $? = 0 ] && ! cmp -s "$tmp/fail/good.pfm" "$tmp/ref.pfm" && [ -z "$(temps "$tmp/fail")" ]'
fi

# --- the framebuffer ---
if [ -w /dev/full ]; then
	g $scene --size 32x24 --spp 1 --quiet --fb /dev/full --fb-geometry 320x240x16 -o "$tmp/fb.ppm" 2> "$tmp/err"
	rc=$?
	check "--fb /dev/full: exit 1 (got $rc)" [ "$rc" = 1 ]
	check "--fb /dev/full: one line '$(cat "$tmp/err")'" eval '[ "$(wc -l < "$tmp/err")" = 1 ] &&
		grep -q "^/dev/full: framebuffer write failed: No space left on device$" "$tmp/err"'
	check "--fb /dev/full: no image written" [ ! -e "$tmp/fb.ppm" ]
else
	skip "/dev/full not writable here"
fi
# a screen that stops taking writes midway (fake /dev/fb0 through fbshim.so,
# mmap refused so tiles go by pwrite, which ioshim.so fails after the clear
# and a few tiles): exit 1, one line, the render stops, -o is not written
fbshim=$GLINT_BUILD/tests/fbshim.so
if [ -f "$fbshim" ] && [ -f "$ioshim" ]; then
	both="$fbshim:$ioshim"
	args=($scene --size 64x48 --spp 64 -j 2 --quiet --fb /dev/fb0 -o "$tmp/fbmid.ppm")
	(export FBSHIM_FILE="$tmp/dev.fb" FBSHIM_W=64 FBSHIM_H=48 FBSHIM_NOMMAP=1 IOSHIM_MATCH=dev.fb \
		IOSHIM_BYTES=$((64 * 48 * 4 + 5000))   # the clear at open, then a few tiles
	 if [ -n "$GLINT_EMU" ]; then exec $GLINT_EMU -E LD_PRELOAD="$both" "$GLINT" "${args[@]}"; fi
	 export LD_PRELOAD="$both" ASAN_OPTIONS=${ASAN_OPTIONS:-}:verify_asan_link_order=0
	 exec "$GLINT" "${args[@]}") 2> "$tmp/err"
	rc=$?
	check "screen failing mid-render: some tiles reached the screen first (the failure was not at open)" \
		[ "$(tr -d '\000' < "$tmp/dev.fb" | wc -c)" -gt 0 ]
	check "screen failing mid-render: exit 1 (got $rc)" [ "$rc" = 1 ]
	check "screen failing mid-render: one line '$(cat "$tmp/err")'" eval '[ "$(wc -l < "$tmp/err")" = 1 ] &&
		grep -q "^/dev/fb0: framebuffer write failed: No space left on device$" "$tmp/err"'
	check "screen failing mid-render: no image written" [ ! -e "$tmp/fbmid.ppm" ]
else
	skip "fbshim.so or ioshim.so not built: a screen failing mid-render not exercised"
fi
# a plain-file framebuffer gets its blocks up front: past ulimit -f that is
# a clear error, not SIGXFSZ (nor SIGBUS from a store through the map)
(ulimit -f 16; exec $GLINT_EMU "$GLINT" $scene --size 32x24 --spp 1 --quiet --fb "$tmp/big.fb" \
	--fb-geometry 640x480x32 -o "$tmp/fb.ppm") 2> "$tmp/err"
rc=$?
check "--fb file past ulimit -f: exit 1, one line '$(cat "$tmp/err")'" eval '[ $rc = 1 ] &&
	[ "$(wc -l < "$tmp/err")" = 1 ] && grep -q "big\.fb: cannot grow to 1228800 bytes: File too large" "$tmp/err"' 
done_tests

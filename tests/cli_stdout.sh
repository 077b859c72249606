#!/usr/bin/env bash
# cli_stdout.sh - -o - (standard output, --format) and -o none (render and
# write nothing): the bytes on standard output are the file's, for every
# format; none writes no file and still prints the timing; a terminal, a
# full device and --format with a file name are clear errors.
set -u
. tests/lib.sh
run() { g scenes/cornell.scn --size 37x23 --spp 2 --quiet "$@"; }
for f in ppm pfm png exr; do
	run -o "$tmp/file.$f"
	run -o - --format $f > "$tmp/out.$f"
	check "-o - --format $f is the .$f file's bytes" cmp -s "$tmp/out.$f" "$tmp/file.$f"
done
run -o - > "$tmp/default"
check "-o - without --format writes PPM" cmp -s "$tmp/default" "$tmp/file.ppm"
root=$PWD
mkdir -p "$tmp/none-dir"
(cd "$tmp/none-dir" && $GLINT_EMU "$GLINT" "$root/scenes/cornell.scn" --size 37x23 --spp 2 --quiet -o none 2> err)
rc=$?
check "-o none: exit 0 ($rc), no file, the timing on stderr ($(cat "$tmp/none-dir/err"))" \
	eval '[ $rc = 0 ] && [ "$(ls "$tmp/none-dir")" = err ] && grep -q "spp reached in" "$tmp/none-dir/err"'
run --format png -o "$tmp/x.png" 2> "$tmp/err"
rc=$?
check "--format with a file name: exit 2, one line ($(cat "$tmp/err"))" eval '[ $rc = 2 ] && [ "$(wc -l < "$tmp/err")" = 1 ] && [ ! -e "$tmp/x.png" ]'
run -o - --format tiff > /dev/null 2> "$tmp/err"
rc=$?
check "--format tiff: exit 2, one line" eval '[ $rc = 2 ] && [ "$(wc -l < "$tmp/err")" = 1 ]'
if [ -w /dev/full ]; then
	run -o - > /dev/full 2> "$tmp/err"
	rc=$?
	check "-o - onto a full device: exit 1, one line ($(cat "$tmp/err"))" eval '[ $rc = 1 ] && [ "$(wc -l < "$tmp/err")" = 1 ] && grep -q "standard output: write failed" "$tmp/err"'
else
	skip "/dev/full not writable here"
fi
# an image is not written onto a terminal (a pseudo-terminal stands in)
out=$($PY - "$GLINT" "$GLINT_EMU" <<'PY'
import os, pty, sys
glint, emu = sys.argv[1], sys.argv[2].split()
pid, fd = pty.fork()
if pid == 0:
    os.execvp((emu + [glint])[0], emu + [glint, 'scenes/cornell.scn', '--size', '8x8', '--spp', '1', '-q', '-o', '-'])
data = b''
while True:
    try:
        chunk = os.read(fd, 4096)
    except OSError:
        break
    if not chunk:
        break
    data += chunk
_, st = os.waitpid(pid, 0)
print(os.WEXITSTATUS(st), len(data), data.decode(errors='replace').strip().replace('\r', ''))
PY
)
check "-o - onto a terminal: exit 2 with one message, no image ($out)" eval 'case "$out" in "2 "*"standard output, which is a terminal"*) true ;; *) false ;; esac'
done_tests

#!/usr/bin/env bash
# cli_stability.sh - every method on every scene, failure cases included:
# the image is finite and non-negative everywhere (no NaN, no Inf, no
# negative radiance), and light does not leak into a closed box.
set -u
. tests/lib.sh
if [ "${GLINT_EMULATED:-0}" = 1 ]; then size=9x7 spp=2; else size=21x15 spp=8; fi

# one python run checks every image: each channel finite and >= 0
i=0
for scene in scenes/*.scn; do
	for m in whitted distrib path path-bsdf path-nee light; do
		i=$((i + 1))
		name="$(basename "$scene" .scn) --method $m"
		if g "$scene" --method $m --size $size --spp $spp --depth 6 --quiet -o "$tmp/o$i.pfm" 2> "$tmp/err"; then
			echo "$tmp/o$i.pfm $name" >> "$tmp/list"
		else
			fail "$name: exit $? $(cat "$tmp/err")"
		fi
	done
done
while read -r line; do
	case "$line" in OK*) pass ;; *) fail "$line" ;; esac
done < <(python3 - "$tmp/list" <<'PY'
import math, sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
for entry in open(sys.argv[1]):
    path, name = entry.rstrip('\n').split(' ', 1)
    w, h, px = read_pfm(path)
    bad = [v for v in px if not math.isfinite(v) or v < 0]
    print(f'OK {name}' if not bad else f'{name}: {len(bad)} NaN, Inf or negative channels, e.g. {bad[:3]}')
PY
)

# a closed box with the lamp outside: nothing gets in, for any method
cat > "$tmp/closed.scn" <<'SCN'
image 8 6
camera eye 0 0 0 look 0 0 -1 fov 70
material wall diffuse 0.7 0.7 0.7
material lamp emit 50 50 50
light point 0 0 5 100
quad -3 5 -1  -3 5 1  3 5 1  3 5 -1 lamp
# a cube of 12 triangles around the camera, faces pointing in and out alike
quad -1 -1 -1  1 -1 -1  1 1 -1  -1 1 -1 wall
quad -1 -1 1  -1 1 1  1 1 1  1 -1 1 wall
quad -1 -1 -1  -1 1 -1  -1 1 1  -1 -1 1 wall
quad 1 -1 -1  1 -1 1  1 1 1  1 1 -1 wall
quad -1 -1 -1  -1 -1 1  1 -1 1  1 -1 -1 wall
quad -1 1 -1  1 1 -1  1 1 1  -1 1 1 wall
SCN
for m in whitted distrib path path-bsdf path-nee light; do
	g "$tmp/closed.scn" --method $m --spp 16 --quiet -o "$tmp/closed-$m.pfm"
done
while read -r line; do
	case "$line" in OK*) pass ;; *) fail "$line" ;; esac
done < <(python3 - "$tmp" <<'PY'
import sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
for m in ('whitted', 'distrib', 'path', 'path-bsdf', 'path-nee', 'light'):
    try:
        w, h, px = read_pfm(f'{sys.argv[1]}/closed-{m}.pfm')
        print('OK' if max(px) == 0.0 else f'light leaks into a closed box with --method {m}: max {max(px)}')
    except (OSError, ValueError) as err:
        print(f'closed box, --method {m}: {err}')
PY
)
done_tests

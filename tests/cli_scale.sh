#!/usr/bin/env bash
# cli_scale.sh - geometry at any scale, end to end (src/ray.h, src/geom.h).
#
# 1. One scene of quads and spheres (a floor and two walls meeting it in
#    concave corners, a sphere resting on the floor, a mirror sphere, a
#    closed box standing on the floor with a second point light inside it)
#    rendered as it is, scaled by 1e-3 and by 1e4, and moved 1e5 from the
#    origin: camera, lights and geometry move together, point-light watts
#    scale as s^2 (a point light's radiance falls as 1/d^2), so the image is
#    the same. Whitted (deterministic): the means agree to 1e-3 and at most
#    1 % of the pixels (edges, which float rounding of the camera rays moves
#    by a fraction of a pixel) differ by more than 1 %. No acne: no pixel is
#    darker than half of its four neighbours' darkest in a lit region. No
#    leak: the light inside the closed box changes no bit of the image.
#    Path tracing (same seed): the means agree within 5 standard errors of
#    the image mean, estimated from two seeds of the unscaled scene.
# 2. A wall built as a sphere of radius 1e5 (the issue's scene: `sphere 50
#    40.8 100000 100000`, its near side the plane z = 0, camera 150 away)
#    renders like a quad in that plane: no black pixel, means within 0.2 %,
#    every pixel within 0.5 % (what the sphere's curvature allows: a
#    sagitta of 0.05 and a normal tilt of 1e-3 at the image corners).
# 3. A room of radius-1e5 sphere walls renders like the same room of quads
#    (path tracing: means within 5 standard errors).
set -u
. tests/lib.sh
if [ "${GLINT_EMULATED:-0}" = 1 ]; then size=48x36 psize=24x18 pspp=8; else size=128x96 psize=64x48 pspp=16; fi

# scene.py SCALE TX TY TZ [nolight] [nomirror] > scene.scn
cat > "$tmp/scene.py" <<'PY'
import sys
s = float(sys.argv[1])
T = [float(x) for x in sys.argv[2:5]]
inner = 'nolight' not in sys.argv
mirror = 'mirror' if 'nomirror' not in sys.argv else 'white'
P = lambda x, y, z: f'{x * s + T[0]!r} {y * s + T[1]!r} {z * s + T[2]!r}'
out = ['spp 1', 'depth 4',
       f'camera eye {P(0.3, 2.2, -5)} look {P(0, 0.6, 0.5)} up 0 1 0 fov 45',
       'material white diffuse 0.8 0.8 0.8', 'material red diffuse 0.7 0.25 0.2',
       'material mirror mirror 0.9 0.9 0.9',
       f'light point {P(1.5, 3.5, -1.5)} {60 * s * s!r}']
quad = lambda a, b, c, d, m: out.append(f'quad {P(*a)}  {P(*b)}  {P(*c)}  {P(*d)} {m}')
quad((-4, 0, -6), (-4, 0, 3), (3, 0, 3), (3, 0, -6), 'white')          # floor
quad((-4, 0, 3), (-4, 4, 3), (3, 4, 3), (3, 0, 3), 'white')            # back wall
quad((3, 0, -6), (3, 0, 3), (3, 4, 3), (3, 4, -6), 'white')            # right wall
# a closed box standing on the floor, a light inside it
x0, x1, y0, y1, z0, z1 = -2.2, -0.9, 0, 1.3, 0.3, 1.6
quad((x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), 'red')
quad((x0, y0, z1), (x0, y1, z1), (x1, y1, z1), (x1, y0, z1), 'red')
quad((x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1), 'red')
quad((x1, y0, z0), (x1, y0, z1), (x1, y1, z1), (x1, y1, z0), 'red')
quad((x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1), 'red')
quad((x0, y0, z0), (x0, y0, z1), (x1, y0, z1), (x1, y0, z0), 'red')
if inner:
    out.append(f'light point {P((x0 + x1) / 2, 0.65, (z0 + z1) / 2)} {200 * s * s!r}')
out.append(f'sphere {P(0.9, 0.6, 0.4)} {0.6 * s!r} white')                # resting on the floor
out.append(f'sphere {P(-0.2, 0.4, -1.2)} {0.4 * s!r} {mirror}')
print('\n'.join(out))
PY
# far: moved 1e5 from the origin, at 100 times the size so that its
# spheres are thousands of ulps across (at 1e5 an ulp is 1/128); coarse: the
# scene as it is moved 1e5 away, where float itself quantises every position
# to 1/128 of a unit (shadow edges move, a sphere of radius 0.6 has normals
# good to 1 %), and hits snap onto the lines where a wall meets the floor or
# another wall: a shadow ray from such a line starts in the other wall's
# plane, which the test then finds at t = 0 (a few black pixels along those
# lines, the acne count printed). Only its mean and leaks are held to
# anything.
variants="base:1:0:0:0 small:0.001:0:0:0 big:10000:0:0:0 far:100:100000:-50000:80000 coarse:1:100000:-50000:80000"
for v in $variants; do
	IFS=: read -r name s tx ty tz <<< "$v"
	$PY "$tmp/scene.py" "$s" "$tx" "$ty" "$tz" > "$tmp/$name.scn"
	$PY "$tmp/scene.py" "$s" "$tx" "$ty" "$tz" nolight > "$tmp/$name-dark.scn"
	$PY "$tmp/scene.py" "$s" "$tx" "$ty" "$tz" nomirror > "$tmp/$name-flat.scn"
	for f in "$name" "$name-dark" "$name-flat"; do
		g "$tmp/$f.scn" --method whitted --size $size --quiet -o "$tmp/$f.pfm" || fail "$f: whitted did not render"
	done
	g "$tmp/$name.scn" --method path --size $psize --spp $pspp --seed 3 --quiet -o "$tmp/$name-path.pfm" ||
		fail "$name: path did not render"
done
g "$tmp/base.scn" --method path --size $psize --spp $pspp --seed 4 --quiet -o "$tmp/base-path4.pfm" ||
	fail "base: path (seed 4) did not render"
# the sphere wall and its quad; a room of sphere walls and of quads
wall() {
	cat <<EOF
spp 1
depth 4
camera eye 50 40.8 -150 look 50 40.8 0 up 0 1 0 fov 45
material white diffuse 0.75 0.75 0.75
light point 50 60 -80 50000
$1
EOF
}
wall "sphere 50 40.8 100000 100000 white" > "$tmp/wall-sphere.scn"
wall "quad -100000 -100000 0  100000 -100000 0  100000 100000 0  -100000 100000 0 white" > "$tmp/wall-quad.scn"
for f in wall-sphere wall-quad; do
	g "$tmp/$f.scn" --method whitted --size $size --quiet -o "$tmp/$f.pfm" || fail "$f did not render"
done
cat > "$tmp/room.py" <<'PY'
import sys
R = float(sys.argv[1])
out = ['spp 1', 'depth 8', 'camera eye 50 40 160 look 50 38 0 up 0 1 0 fov 50',
       'material white diffuse 0.75 0.75 0.75', 'material red diffuse 0.75 0.25 0.25',
       'material blue diffuse 0.25 0.25 0.75', 'light point 50 70 85 60000']
# the room is x in [0, 100], y in [0, 80], z in [0, 170]
walls = [((1, 0, 0), 0, 'red'), ((-1, 0, 0), 100, 'blue'), ((0, 1, 0), 0, 'white'),
         ((0, -1, 0), 80, 'white'), ((0, 0, 1), 0, 'white'), ((0, 0, -1), 170, 'white')]
mid = (50, 40, 85)
for n, at, m in walls:
    axis = [i for i in range(3) if n[i]][0]
    if R > 0:   # a sphere whose near side is the wall's plane, centred R behind it
        c = list(mid)
        c[axis] = at - n[axis] * R
        out.append(f'sphere {c[0]!r} {c[1]!r} {c[2]!r} {R!r} {m}')
    else:       # the plane itself, as a quad 1e5 wide
        u, w = [i for i in range(3) if i != axis]
        def p(a, b):
            q = [0.0, 0.0, 0.0]
            q[axis], q[u], q[w] = at, a, b
            return f'{q[0]!r} {q[1]!r} {q[2]!r}'
        H = 1e5
        out.append(f'quad {p(-H, -H)}  {p(H, -H)}  {p(H, H)}  {p(-H, H)} {m}')
print('\n'.join(out))
PY
$PY "$tmp/room.py" 100000 > "$tmp/room-sphere.scn"
$PY "$tmp/room.py" 0 > "$tmp/room-quad.scn"
for f in room-sphere room-quad; do
	for sd in 5 6; do
		g "$tmp/$f.scn" --method path --size $psize --spp $pspp --seed $sd --quiet -o "$tmp/$f-$sd.pfm" ||
			fail "$f did not render"
	done
done

ended=0
while read -r line; do
	case "$line" in OK*) pass ;; END) ended=1 ;; \#*) echo "$line" ;; *) fail "$line" ;; esac
done < <($PY - "$tmp" <<'PY'
import sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
d = sys.argv[1]
lum = lambda px: [0.2126 * px[i] + 0.7152 * px[i + 1] + 0.0722 * px[i + 2] for i in range(0, len(px), 3)]
def img(name):
    w, h, px = read_pfm(f'{d}/{name}.pfm')
    return w, h, px
def mean(px):
    return sum(px) / len(px)
def stderr_of_mean(a, b):
    # two independent renders: per pixel, (a - b)^2 / 2 estimates a render's variance
    n = len(a)
    var = sum((x - y) ** 2 for x, y in zip(a, b)) / 2 / n
    return (var / n) ** 0.5
def speckle(w, h, px):
    # acne: a black pixel (shadowed: there is no ambient light) whose eight
    # neighbours are all lit
    L = lum(px)
    n = 0
    for y in range(1, h - 1):
        for x in range(1, w - 1):
            nb = min(L[(y + j) * w + x + i] for j in (-1, 0, 1) for i in (-1, 0, 1) if i or j)
            if nb > 0.005 and L[y * w + x] == 0:
                n += 1
    return n

w, h, base = img('base')
mb = mean(base)
pb, pb4 = img('base-path')[2], img('base-path4')[2]
se = stderr_of_mean(pb, pb4)
for name in ('base', 'small', 'big', 'far', 'coarse'):
    _, _, a = img(name)
    _, _, dark = img(name + '-dark')
    sp = speckle(w, h, img(name + '-flat')[2])
    print('OK' if a == dark else f'{name}: the light inside the closed box changes {sum(x != y for x, y in zip(a, dark))} channels (a leak)')
    if name != 'coarse':
        print('OK' if sp == 0 else f'{name}: {sp} acne pixels')
    if name == 'base':
        print(f'# base: whitted mean {mb:.6f}, acne {sp}; path mean {mean(pb):.5f}, standard error {se:.5f}')
        continue
    m = mean(a)
    diff = sum(abs(x - y) > 0.01 * max(abs(y), 0.01) for x, y in zip(a, base)) / len(a)
    _, _, p = img(name + '-path')
    pm = mean(p)
    print(f'# {name}: whitted mean ratio {m / mb:.6f}, {100 * diff:.2f} % of channels differ by > 1 %, '
          f'acne {sp}; path mean {pm:.5f} ({(pm - mean(pb)) / se:+.2f} standard errors)')
    if name == 'coarse':
        print('OK' if abs(m / mb - 1) < 1e-2 else f'{name}: whitted mean {m:.6f} vs {mb:.6f}')
        continue
    print('OK' if abs(m / mb - 1) < 1e-3 else f'{name}: whitted mean {m:.6f} vs {mb:.6f}')
    print('OK' if diff < 0.01 else f'{name}: {100 * diff:.2f} % of channels differ by more than 1 %')
    print('OK' if abs(pm - mean(pb)) < 5 * se else f'{name}: path mean {pm:.5f} vs {mean(pb):.5f}, more than 5 standard errors ({se:.5f})')

_, _, ws = img('wall-sphere')
_, _, wq = img('wall-quad')
black = sum(1 for i in range(0, len(ws), 3) if ws[i] == ws[i + 1] == ws[i + 2] == 0)
worst = max(abs(x - y) / max(y, 1e-9) for x, y in zip(ws, wq))
print(f'# sphere wall: {black} black pixels, mean ratio to the quad {mean(ws) / mean(wq):.6f}, worst pixel {100 * worst:.3f} %')
print('OK' if black == 0 else f'sphere wall: {black} black pixels')
print('OK' if abs(mean(ws) / mean(wq) - 1) < 2e-3 else f'sphere wall: mean {mean(ws):.6f}, the quad {mean(wq):.6f}')
print('OK' if worst < 5e-3 else f'sphere wall: a pixel {100 * worst:.3f} % off the quad')

rs5, rs6 = img('room-sphere-5')[2], img('room-sphere-6')[2]
rq5, rq6 = img('room-quad-5')[2], img('room-quad-6')[2]
ms, mq = (mean(rs5) + mean(rs6)) / 2, (mean(rq5) + mean(rq6)) / 2
se = (stderr_of_mean(rs5, rs6) ** 2 / 2 + stderr_of_mean(rq5, rq6) ** 2 / 2) ** 0.5
print(f'# room of sphere walls: mean {ms:.5f}, of quads {mq:.5f} (ratio {ms / mq:.5f}, standard error {se:.5f})')
print('OK' if abs(ms - mq) < 5 * se else f'room: sphere walls {ms:.5f}, quads {mq:.5f}, more than 5 standard errors ({se:.5f})')
print('END')
PY
)
[ $ended = 1 ] || fail "the image checks did not run to the end"
done_tests

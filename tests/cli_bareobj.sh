#!/usr/bin/env bash
# cli_bareobj.sh - a bare OBJ (a model given without a .scn) and its
# automatic view: one warning line when the model is a room whose walls close
# in its centre (the camera outside sees only their outer side), none for a
# closed solid, an open room or a camera given with --eye/--look; and the
# default samples per pixel by method (16 for the methods that sample their
# light, 1 for whitted and distrib; --spp wins).
set -u
. tests/lib.sh
meshes=${GLINT_SHARED:-../shared}/meshes

# a 2x2x2 cube around the origin, its faces wound towards the inside (a
# room) or the outside (a solid), and the room with its +z wall taken away
printf 'v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n' > "$tmp/v"
room='f 1 2 3 4\nf 1 5 6 2\nf 4 3 7 8\nf 1 4 8 5\nf 2 6 7 3\n'
{ cat "$tmp/v"; printf "$room"'f 5 8 7 6\n'; } > "$tmp/room.obj"
{ cat "$tmp/v"; printf "$room"; } > "$tmp/open.obj"
{ cat "$tmp/v"; printf 'f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n'; } > "$tmp/solid.obj"

# r NAME MODEL ARGS...: renders 8x6 to nothing, stderr in $tmp/NAME.err
r() { local n=$1 m=$2; shift 2; g -q --size 8x6 -o none "$m" "$@" 2> "$tmp/$n.err"; echo $? > "$tmp/$n.rc"; }
warned() { grep -q 'walls close in its centre' "$tmp/$1.err"; }

r room "$tmp/room.obj"
check "closed room: exit 0 ($(cat "$tmp/room.rc"))" [ "$(cat "$tmp/room.rc")" = 0 ]
check "closed room: one warning line ($(head -c 300 "$tmp/room.err"))" \
	eval 'warned room && [ "$(grep -c "" "$tmp/room.err")" = 2 ]'   # the warning, then -o none's spp line
check "closed room: it names the model and suggests the centre as the eye" \
	grep -qE "room\.obj: .*--eye X,Y,Z --look X,Y,Z, e\.g\. --eye 0,0,0 --look [0-9.]+,0,0$" "$tmp/room.err"
for m in solid open; do
	r $m "$tmp/$m.obj"
	check "$m box: exit 0 and no warning ($(head -c 300 "$tmp/$m.err"))" \
		eval '[ "$(cat "$tmp/$m.rc")" = 0 ] && ! warned $m'
done
# the suggested view is taken as given: no warning from inside, nor with --look alone
r inside "$tmp/room.obj" --eye 0,0,0 --look 0.5,0,0
check "closed room seen from --eye/--look inside: no warning" eval '[ "$(cat "$tmp/inside.rc")" = 0 ] && ! warned inside'
r look "$tmp/room.obj" --look 0,0,0
check "closed room with --look: no warning" eval '! warned look'
# the warning is only for a bare OBJ: the same room through a scene file is the scene's camera
printf 'image 8 6\ncamera eye 0 5 9 look 0 0 0 up 0 1 0 fov 40\nmaterial w diffuse 0.5 0.5 0.5\nlight point 0 0 0 10\nmesh %s mat w\n' \
	"$tmp/room.obj" > "$tmp/room.scn"
r scn "$tmp/room.scn"
check "room through a .scn: exit 0, no warning ($(head -c 300 "$tmp/scn.err"))" \
	eval '[ "$(cat "$tmp/scn.rc")" = 0 ] && ! warned scn'

# the shared meshes: Sponza is a closed room, the Cornell box's front is open
if [ "${GLINT_EMULATED:-0}" = 1 ]; then
	skip "emulated: Sponza's BVH build takes minutes under qemu (the shared-mesh room cases)"
elif [ -f "$meshes/sponza.obj" ] && [ -f "$meshes/CornellBox-Original.obj" ]; then
	r sponza "$meshes/sponza.obj" --size 4x3
	check "sponza.obj: exit 0 and the warning ($(head -c 300 "$tmp/sponza.err"))" \
		eval '[ "$(cat "$tmp/sponza.rc")" = 0 ] && warned sponza'
	r cornell "$meshes/CornellBox-Original.obj"
	check "CornellBox-Original.obj (open front): no warning ($(head -c 300 "$tmp/cornell.err"))" \
		eval '[ "$(cat "$tmp/cornell.rc")" = 0 ] && ! warned cornell'
else
	skip "$meshes/sponza.obj or CornellBox-Original.obj not found: the shared-mesh room cases"
fi

# default samples per pixel of a bare OBJ, by method (-o none prints the spp reached)
spp_of() { sed -n 's/^glint: \([0-9]*\) spp reached.*/\1/p' "$tmp/$1.err"; }
for case in "path 16" "path-bsdf 16" "path-nee 16" "light 16" "whitted 1" "distrib 1"; do
	set -- $case
	r "m-$1" "$tmp/solid.obj" --method $1
	check "bare OBJ, --method $1: $2 spp by default (got $(spp_of "m-$1"))" [ "$(spp_of "m-$1")" = $2 ]
done
r auto "$tmp/solid.obj"
check "bare OBJ, automatic method (a point light: whitted): 1 spp (got $(spp_of auto))" [ "$(spp_of auto)" = 1 ]
r given "$tmp/solid.obj" --method path --spp 3
check "bare OBJ, --method path --spp 3: --spp wins (got $(spp_of given))" [ "$(spp_of given)" = 3 ]
# an emitting face makes the automatic method path, and so 16 spp
printf 'newmtl glow\nKd 0 0 0\nKe 4 4 4\nnewmtl w\nKd 0.5 0.5 0.5\n' > "$tmp/lit.mtl"
{ printf 'mtllib lit.mtl\n'; cat "$tmp/v"; printf 'usemtl w\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 1 5 8 4\nf 2 3 7 6\nusemtl glow\nf 4 8 7 3\n'; } > "$tmp/lit.obj"
r lit "$tmp/lit.obj"
check "bare OBJ with an emitter (automatic: path): 16 spp (got $(spp_of lit); $(head -c 200 "$tmp/lit.err"))" [ "$(spp_of lit)" = 16 ]
# a scene file keeps its own spp line
printf 'image 8 6\nspp 2\nmethod path\nmaterial w diffuse 0.5 0.5 0.5\nlight point 0 3 0 10\nmesh %s mat w\n' "$tmp/solid.obj" > "$tmp/s.scn"
r scnspp "$tmp/s.scn"
check "a .scn scene's spp line is kept (got $(spp_of scnspp))" [ "$(spp_of scnspp)" = 2 ]
done_tests

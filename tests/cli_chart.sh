#!/usr/bin/env bash
# cli_chart.sh - glint chart --quick on two scenes, its outputs checked
# independently of glint (python3: csv, xml.etree, zlib): a CSV row for
# every method, mode and budget; relMSE falling with samples for the
# unbiased path tracer (at equal samples, the same bits on any machine; at
# equal time, strictly only where 4x the budget reached 2x the samples: a
# loaded machine may reach the same count, and then the same bits); one SVG polyline and one legend entry per method;
# the stability columns (dropped, fireflies, max_err) are there and sane;
# the equal-time strip decodes at the size the scene gives; the index links
# every file there is and nothing that is not there. Bad input: one line,
# exit 2, nothing written.
set -u
. tests/lib.sh

if [ "${GLINT_EMULATED:-0}" = 1 ]; then
	# the chart is wall-clock budgets against a reference: under an
	# emulator 0.1 s reaches not even one pass, so there is nothing to chart
	skip "glint chart under emulation: time budgets are meaningless at emulated speed"
	done_tests
	exit
fi

# bad input first: nothing may be created
g chart --bogus -o "$tmp/bad" 2> "$tmp/bad.err"
rc=$?
check "chart --bogus exits 2 (got $rc)" [ "$rc" = 2 ]
check "chart --bogus says one line" [ "$(wc -l < "$tmp/bad.err")" = 1 ]
g chart --quick -o "$tmp/bad" scenes/cornell.scn "$tmp/missing.scn" 2> "$tmp/bad.err"
rc=$?
check "chart with a missing scene exits 2 (got $rc)" [ "$rc" = 2 ]
check "chart with a missing scene names it" grep -q "missing.scn" "$tmp/bad.err"
check "chart with a missing scene writes nothing" [ ! -e "$tmp/bad" ]

# the options are a cli.c table, spelled as rendering's; messages speak as
# "glint chart", one line, exit 2, nothing written
bad() {   # expected message part, then the arguments
	local want=$1; shift
	g chart "$@" -o "$tmp/bad" scenes/cornell.scn 2> "$tmp/bad.err"
	local rc=$?
	check "chart $*: exit 2 (got $rc), one line 'glint chart: ...$want...' ($(head -c 120 "$tmp/bad.err"))" \
		eval '[ "$rc" = 2 ] && [ "$(wc -l < "$tmp/bad.err")" = 1 ] && grep -q "^glint chart: .*$want" "$tmp/bad.err" && [ ! -e "$tmp/bad" ]'
}
bad "unknown option: --bogus (see glint chart --help)" --bogus
bad "-j wants 1..256 threads, got: 0" -j0
bad "--threads wants 1..256 threads, got: 300" --threads=300
bad "--quick.*takes no value\|takes no value.*--quick" --quick=1
bad "--bvh wants fast, compact or ref, got: nope" --bvh=nope
bad "--eye does not apply" --eye 1,2,3
g chart -j 1 -o "$tmp/bad" -- -missing.scn 2> "$tmp/bad.err"
rc=$?
check "chart -- -missing.scn: the word after -- is a scene (exit $rc: $(head -c 120 "$tmp/bad.err"))" \
	eval '[ "$rc" = 2 ] && grep -q -- "-missing.scn" "$tmp/bad.err" && ! grep -q "unknown option" "$tmp/bad.err" && [ ! -e "$tmp/bad" ]'
help=$(g chart --help); rc=$?
check "chart --help: exit 0 and every option listed" eval '[ "$rc" = 0 ] && for o in "-o, --output" --quick "-j, --threads" "--bvh " --bvh-quality --write-lights "-h, --help"; do echo "$help" | grep -q -- "$o" || exit 1; done'
g chart --write-lights="$tmp/lights.scn"
check "chart --write-lights=FILE writes the 10^4 lamps ($(grep -c '^quad' "$tmp/lights.scn" 2>/dev/null) quads)" \
	[ "$(grep -c '^quad' "$tmp/lights.scn" 2>/dev/null)" = 10001 ]

# cornell: area light (no whitted); fail_mirror: a point light too (all six)
out="$tmp/chart"
if ! g chart --quick -j2 --output="$out" -- scenes/cornell.scn scenes/fail_mirror.scn 2> "$tmp/chart.err"; then
	fail "glint chart --quick failed: $(tail -n 3 "$tmp/chart.err")"
	done_tests
	exit
fi
pass

$PY - "$out" <<'PYEOF' > "$tmp/py.out" 2>&1
import csv, os, re, sys
import xml.etree.ElementTree as ET
sys.path.insert(0, "tests")
from png_decode import read_png

out = sys.argv[1]
bad = []
def check(what, ok):
    print(("PASS " if ok else "FAIL ") + what)

times, spps = ["0.1", "0.2", "0.4"], ["1", "4", "16"]
expect = {
    "cornell": ["distrib", "path", "path-bsdf", "light", "path-nee"],
    "fail_mirror": ["whitted", "distrib", "path", "path-bsdf", "light", "path-nee"],
}
index = open(os.path.join(out, "index.md")).read()
for name, methods in expect.items():
    rows = list(csv.DictReader(open(os.path.join(out, name + ".csv"))))
    m = re.search(r"`[^`]*%s\.scn` at (\d+)x(\d+)" % re.escape(name), index)
    w, h = int(m.group(1)), int(m.group(2))
    have = {(r["method"], r["mode"], r["budget"]) for r in rows}
    want = {(m, "time", b) for m in methods for b in times} | {(m, "spp", b) for m in methods for b in spps}
    check(f"{name}: a CSV row for every method, mode and budget (missing {sorted(want - have)})", want <= have)
    check(f"{name}: only the methods that can render it ({sorted({r['method'] for r in rows})})",
          {r["method"] for r in rows} == set(methods))
    check(f"{name}: equal-sample rows reach their count",
          all(r["spp"] == r["budget"] for r in rows if r["mode"] == "spp"))
    check(f"{name}: every relMSE is finite and >= 0",
          all(float(r["relmse"]) >= 0 and float(r["relmse"]) < float("inf") for r in rows))
    # stability: integers for the counts; the largest per-pixel error is at
    # least their mean, relMSE (no scene here makes a NaN: nothing dropped)
    check(f"{name}: every row has dropped, fireflies and max_err columns",
          all(r.get("dropped", "").isdigit() and r.get("fireflies", "").isdigit() and r.get("max_err") for r in rows))
    check(f"{name}: max_err >= relMSE on every row",
          all(float(r["max_err"]) >= float(r["relmse"]) * (1 - 1e-5) for r in rows))
    check(f"{name}: no samples dropped, no non-finite channel",
          all(r["dropped"] == "0" and r["nonfinite"] == "0" for r in rows))
    check(f"{name}: fireflies are pixels, at most the image's",
          all(int(r["fireflies"]) <= w * h for r in rows))
    sec = index.split("## " + name + "\n", 1)[1].split("\n## ", 1)[0]
    check(f"{name}: the index table has the stability columns and a row per method",
          "| dropped | fireflies | max err |" in sec and
          all(re.search(r"^\| %s \| \d+ \| [^|]+\| [^|]+\| [^|]+\| \d+ \| \d+ \| [^|]+\|" % re.escape(m), sec, re.M)
              for m in methods))
    rel = {(r["method"], r["mode"], r["budget"]): float(r["relmse"]) for r in rows}
    spp = {(r["method"], r["mode"], r["budget"]): int(r["spp"]) for r in rows}
    # path is unbiased: 16x the samples is 16x less variance; the same seed
    # and sampler make these rows the same bits on any machine
    for m in ("path", "path-nee"):
        a, b = rel[(m, "spp", "1")], rel[(m, "spp", "16")]
        check(f"{name}: {m} relMSE at 16 spp ({b:.3g}) below a quarter of 1 spp's ({a:.3g})", b < a / 4)
    # 4x the time: more passes give lower error; on a machine so loaded that
    # both budgets reached the same passes the images are the same bits
    lo, hi = ("path", "time", "0.1"), ("path", "time", "0.4")
    if spp[lo] == 0:
        # not one whole pass: a partial image, whose error is the clock's
        print(f"SKIP {name}: path at 0.1 s did not finish one pass (machine loaded)")
    elif spp[hi] >= 2 * spp[lo]:
        check(f"{name}: path at 0.4 s ({spp[hi]} spp, relMSE {rel[hi]:.3g}) below 0.1 s ({spp[lo]} spp, {rel[lo]:.3g})",
              rel[hi] < rel[lo])
    elif spp[hi] == spp[lo]:
        check(f"{name}: path at 0.4 s reached the passes of 0.1 s ({spp[hi]} spp): the same bits, same error",
              rel[hi] == rel[lo])
    else:
        print(f"SKIP {name}: path at 0.4 s reached {spp[hi]} spp, under twice 0.1 s's {spp[lo]} (machine loaded)")
    # the chart: one polyline and one legend entry per method, in its colour
    svg = ET.parse(os.path.join(out, name + ".svg")).getroot()
    ns = "{http://www.w3.org/2000/svg}"
    lines = [p for p in svg.iter(ns + "polyline")]
    check(f"{name}: one SVG polyline per method ({len(lines)})",
          sorted(p.get("data-method") for p in lines) == sorted(methods))
    whole = {m: sum(1 for b in times if spp[(m, "time", b)] > 0) for m in methods}
    check(f"{name}: every polyline has a point per time budget that reached a whole pass",
          all(len(p.get("points").split()) == whole[p.get("data-method")] for p in lines))
    legend = [g for g in svg.iter(ns + "g") if g.get("class") == "legend"]
    names = [g.find(ns + "text").text for g in legend]
    check(f"{name}: a legend entry per method ({names})", sorted(names) == sorted(methods))
    colour = {p.get("data-method"): p.get("stroke") for p in lines}
    check(f"{name}: each legend entry shows its line's colour and a marker",
          all(g.find(ns + "line").get("stroke") == colour[g.find(ns + "text").text] and
              len([c for c in g if c.tag != ns + "line" and c.tag != ns + "text"]) == 1 for g in legend))
    # the strip: decodes (CRCs, zlib), reference + one cell per method, two rows
    m = re.search(r"`[^`]*%s\.scn` at (\d+)x(\d+)" % re.escape(name), index)
    w, h = int(m.group(1)), int(m.group(2))
    pw, ph, pix, srgb, _ = read_png(os.path.join(out, name + "-strip.png"))
    check(f"{name}: strip is {pw}x{ph}, want reference + {len(methods)} cells of {w}x{h} in two rows",
          (pw, ph) == (2 + (len(methods) + 1) * (w + 2), 2 + 2 * (h + 2)))
    check(f"{name}: strip is not blank", len(set(pix)) > 16)
    # the reference's error bound is stated
    check(f"{name}: index states the reference's own error",
          re.search(r"## %s\n\n.*reference's own relMSE is about [0-9.e+-]+" % re.escape(name), index) is not None)

links = set(re.findall(r"\]\(([^)#]+)\)", index))
files = set(os.listdir(out)) - {"index.md"}
check(f"index links only files that exist (dangling: {sorted(links - files)})", links <= files)
check(f"index links every file (unlinked: {sorted(files - links)})", files <= links)
check("index names the machine, threads and version",
      re.search(r"with glint \S+ on .+; .+, \d+ threads", index) is not None)
check("index gives the command", "`glint chart --quick -j2 --output=" in index)
PYEOF
while read -r verdict what; do
	case $verdict in
	PASS) pass ;;
	FAIL) fail "$what" ;;
	SKIP) skip "$what" ;;
	*) fail "checker: $verdict $what" ;;
	esac
done < "$tmp/py.out"

# the biased methods' mean bias in the index is what glint diff measures on
# the same image: the chart's equal-sample renders are Sobol, seed 1, at the
# chart's size, which a render with those flags reproduces bit for bit
for sm in "cornell distrib" "fail_mirror whitted" "fail_mirror distrib"; do
	set -- $sm
	sec=$(awk -v h="## $1" '$0 == h { on = 1; next } /^## / { on = 0 } on' "$out/index.md")
	size=$(echo "$sec" | sed -n 's/.*\.scn` at \([0-9]*x[0-9]*\)\..*/\1/p' | head -n 1)
	said=$(echo "$sec" | sed -n "s/^Mean bias of the biased methods, .* at 16 spp (Sobol, seed 1):.* $2 \([-+][0-9.]*[0-9]\)[ ,.].*/\1/p")
	g "scenes/$1.scn" --size "$size" --method "$2" --spp 16 --sampler sobol --seed 1 --quiet -o "$tmp/bias.pfm"
	d=$(g diff "$tmp/bias.pfm" "$out/$1-ref.pfm")
	meas=$($PY -c "import sys; f = dict(w.split('=') for w in sys.argv[1].split()[1:]); print((float(f['mean']) - float(f['mean_ref'])) / float(f['mean_ref']))" "$d")
	check "$1: the index states $2's mean bias (${said:-none}) and it is glint diff's ($meas)" \
		eval '[ -n "$said" ] && $PY -c "import sys; sys.exit(0 if abs(float(sys.argv[1]) - float(sys.argv[2])) < 2e-5 else 1)" "$said" "$meas"'
done
sec=$(awk '$0 == "## cornell" { on = 1; next } /^## / { on = 0 } on' "$out/index.md")
check "cornell: no bias stated for the unbiased methods" eval '! echo "$sec" | grep "^Mean bias" | grep -Eq " (path|path-nee|path-bsdf|light) "'
done_tests

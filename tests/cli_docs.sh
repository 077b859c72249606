#!/usr/bin/env bash
# cli_docs.sh - the manuals cover the code: every word the scene parser
# matches (src/scene_parse.c's lex_is calls) appears in glint(5), every
# option of the render parser's tables (src/main.c's and the shared one in
# src/cli.c) and of glint chart's (src/chart.c) in glint(1), and both pages format
# without a warning where groff is installed.
set -u
. tests/lib.sh
missing=$($PY - <<'PY'
import re
src = open('src/scene_parse.c').read()
words = sorted(set(re.findall(r'lex_is\(t, n, "([a-z]+)"\)', src)))
page = open('src/glint.5').read().replace('\\-', '-')
text = re.sub(r'\\f[BIRP]', ' ', page)
print(' '.join(w for w in words if not re.search(r'\b%s\b' % w, text)) or 'none')
PY
)
check "glint(5) names every word the scene parser takes (missing: $missing)" [ "$missing" = none ]
missing=$($PY - <<'PY'
import re
def table(path, name):
    src = open(path).read()
    t = src[src.index('cli_opt %s[]' % name):]
    t = t[:t.index('};')]
    return [n for row in re.findall(r'\{ "([^"]+)", (?:"([^"]+)"|NULL), \d+, \w+ \}', t) for n in row if n]
names = table('src/main.c', 'render_opts') + table('src/cli.c', 'cli_shared_opts') + \
    table('src/chart.c', 'chart_opts_table')
if len(names) < 30:
    names.append('(the tables were not read: %d names)' % len(names))
page = open('src/glint.1').read().replace('\\-', '-')
print(' '.join(n for n in names if n not in page) or 'none')
PY
)
check "glint(1) names every render option (missing: $missing)" [ "$missing" = none ]
if command -v groff >/dev/null 2>&1; then
	for p in src/glint.1 src/glint.5; do
		warn=$(groff -man -Tutf8 -ww "$p" 2>&1 >/dev/null)
		check "$p formats without a warning ($warn)" [ -z "$warn" ]
	done
else
	skip "groff not installed: the man pages are not formatted"
fi
done_tests

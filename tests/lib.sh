# lib.sh - the shell side of tests/t.h: pass, fail, check, skip, done_tests,
# and the preamble every tests/cli_*.sh shares.
t_pass=0 t_fail=0 t_skip=0
pass() { t_pass=$((t_pass + 1)); }
fail() { t_fail=$((t_fail + 1)); echo "FAIL $*"; }
skip() { t_skip=$((t_skip + 1)); echo "SKIP $*"; }
# check "what" command...: passes when the command succeeds
check() { local what=$1; shift; if "$@"; then pass; else fail "$what"; fi; }
done_tests() { echo "T passed=$t_pass failed=$t_fail skipped=$t_skip"; [ "$t_fail" = 0 ]; }
: "${GLINT:?GLINT must name the glint binary (tests/run.sh sets it)}"
GLINT_EMU=${GLINT_EMU:-}
# every script: a scratch folder removed on exit, g to run glint (under the
# emulator when there is one), PY the system python (a version-manager shim
# costs a second per start)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
g() { $GLINT_EMU "$GLINT" "$@"; }
if [ -x /usr/bin/python3 ]; then PY=/usr/bin/python3; else PY=python3; fi

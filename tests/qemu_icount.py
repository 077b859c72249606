#!/usr/bin/env python3
"""qemu_icount.py LOG BENCH_STDOUT - guest instructions per ray from a qemu-user log.
   qemu_icount.py ranges NM_S_OUTPUT NAMES - the -dfilter list for those functions.

The ARM side of tests/bench.sh's instruction counts, without valgrind and
without a TCG plugin: a static `glint bench --threads 1 --reps 1 --modes M`
runs under

    qemu-aarch64 -d in_asm,exec,nochain -dfilter LO..HI,PLAT_NOW+LEN -D LOG

so that qemu logs every translated block (its guest instructions) and, with
chaining off, every execution of a block, but only for blocks inside the
filtered ranges: the text of glint's accel and bench code, and plat_now.
Executions from the first block of bench_worker_<set> up to the next
plat_now (run_timed reads the clock as soon as the worker returns) are one
set's trace; their instructions are summed and divided by the set's rays
(its RESULT line). Code outside the ranges (libc's memcpy, libm) is not
counted, so this is a slight undercount of the traversal's own instructions.
Prints "SET INSTR_PER_RAY" per set.
"""
import re
import sys

if sys.argv[1] == 'ranges':
    # `nm -S --defined-only BINARY` lines "ADDR SIZE TYPE NAME"; Thumb symbols
    # carry bit 0, which is not part of the address.
    want = set(open(sys.argv[3]).read().split()) | {'plat_now'}
    out = []
    for line in open(sys.argv[2]):
        w = line.split()
        if len(w) == 4 and w[2] in 'tT' and w[3] in want and int(w[1], 16) > 0:
            out.append('0x%x+0x%x' % (int(w[0], 16) & ~1, int(w[1], 16)))
    print(','.join(out))
    sys.exit(0)

log, out = sys.argv[1], sys.argv[2]
rays = {}
for line in open(out):
    m = re.match(r'RESULT .* test=(\w+?)_\w+ threads=1 rays=(\d+)', line)
    if m:
        rays[m.group(1)] = int(m.group(2))

size = {}        # block start pc -> guest instructions
cur = None       # pc of the block being read from an IN: listing
start_re = re.compile(r'^0x([0-9a-f]+):')
trace_re = re.compile(r'^Trace \d+: 0x[0-9a-f]+ \[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\] (\S+)')
count = {}
active = None
with open(log, errors='replace') as f:
    for line in f:
        if line.startswith('IN:'):
            cur = None
            n = 0
            continue
        m = start_re.match(line)
        if m:
            if cur is None:
                cur = int(m.group(1), 16)
                size[cur] = 0
            size[cur] += 1
            continue
        m = trace_re.match(line)
        if m:
            cur = None
            pc, sym = int(m.group(1), 16), m.group(2)
            if sym.startswith('bench_worker_') and active is None:
                active = sym[len('bench_worker_'):]
            elif sym == 'plat_now':
                active = None
            if active:
                count[active] = count.get(active, 0) + size.get(pc, 0)
for s in ('primary', 'bounce', 'shadow'):
    if s in count and rays.get(s):
        print(s, count[s] // rays[s])
    else:
        print(s, '-')

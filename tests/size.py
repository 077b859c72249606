#!/usr/bin/env python3
"""size.py - what glint costs in bytes, per target and per feature (`make size`).

    python3 tests/size.py [--no-build] [--record] [--objects] [TARGET...]

TARGETs (default: x86-64 aarch64 armv7 riscv64; also x86-64-native,
x86-64-sse, x86-64-avx2, x86-64-scalar, aarch64-scalar, armv7-scalar): each is a plain
`make` of that configuration (its default SIMD unless the name says
scalar/sse/avx2; x86-64 is the dispatching build, x86-64-native NATIVE=1), the
build folder `make print-build` names. Without --no-build the script runs
`make -s -j2 ... all` for each first (a no-op when it is up to date); with
it, a target that is not built is skipped. A target whose cross compiler is
not installed is skipped with the reason.

Method. "stripped" is the size of `<triplet>-strip -o` of the binary: what
a board stores. The feature rows come from the link map the build writes
beside the binary (glint.map, -Wl,-Map): every input section the linker
placed in an output section that survives strip and takes file space
(allocated, not NOBITS: code, read-only data, data, unwind tables) is
credited to its object file, and the object files are summed per feature
(FEATURES below, by file name). The rows add up to the stripped size but for
"ELF, dynamic linking, padding" (headers, .dynsym/.plt/.got and the like,
alignment fill), which is the remainder; merged string sections are
credited before the linker merges them, so that remainder can absorb a few
bytes either way. ".bss/.tbss" is the zero-filled static memory the binary
asks for at run time (not in the file).

--objects adds the bytes of every object file (the plan of a build that
leaves files out). --record rewrites tests/size-budget.txt: per build folder, the stripped size
and the loaded-section bytes measured now + 5 %, which tests/cli_size.sh holds every build to.
"loaded" is the sum of those sections' sizes: the stripped file without its
alignment padding, which on aarch64 (64 KiB segment alignment) makes the file
grow in steps.
"""
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUDGET = os.path.join(ROOT, 'tests', 'size-budget.txt')
MARGIN = 1.05

# name -> (make arguments, triplet prefix of the cross tools; '' = native)
TARGETS = {
    'x86-64': ([], ''),
    'x86-64-native': (['NATIVE=1'], ''),
    'x86-64-avx2': (['SIMD=avx2'], ''),
    'x86-64-sse': (['SIMD=sse'], ''),
    'x86-64-scalar': (['SIMD=scalar'], ''),
    'aarch64': (['CROSS_COMPILE=aarch64-linux-gnu-'], 'aarch64-linux-gnu-'),
    'aarch64-scalar': (['CROSS_COMPILE=aarch64-linux-gnu-', 'SIMD=scalar'], 'aarch64-linux-gnu-'),
    'armv7': (['CROSS_COMPILE=arm-linux-gnueabihf-'], 'arm-linux-gnueabihf-'),
    'armv7-scalar': (['CROSS_COMPILE=arm-linux-gnueabihf-', 'SIMD=scalar'], 'arm-linux-gnueabihf-'),
    'riscv64': (['CROSS_COMPILE=riscv64-linux-gnu-'], 'riscv64-linux-gnu-'),
}
DEFAULT = ['x86-64', 'aarch64', 'armv7', 'riscv64']

# Features by object file (base name without .o), in table order; every
# object of glint not named here is "core". What a tiny build would drop
# file by file (main.c's commands and flags that reach them need a stub).
FEATURES = [
    ('integrator: whitted', ['itg_whitted']),
    ('integrator: distrib', ['itg_distrib']),
    ('integrator: path', ['itg_path']),
    ('integrator: light', ['itg_light']),
    ('bench (glint bench)', ['bench', 'bench_rays', 'machine']),
    ('merge (glint merge)', ['merge', 'rfile']),
    ('chart (glint chart)', ['chart', 'metric']),
    ('PNG writer', ['png_builtin', 'png_libpng', 'crc']),
    ('EXR writer', ['exr']),
    ('deflate (PNG, EXR)', ['deflate']),
    ('framebuffer sink', ['fb']),
    ('packet + stream kernels', ['accel_packet', 'accel_anyhit', 'accel_stream', 'accel_block']),
    ('single-ray traversal and the face', ['accel_single', 'accel']),
    ('reference traversal', ['accel_ref']),
    ('BVH build', ['bvh', 'accel_build']),
    ('scene + OBJ loading', ['lex', 'load', 'scene_parse', 'obj']),
    ('--explain', ['explain']),
    ('spectrum (not yet used)', ['spectrum']),
    # the dispatching build (SIMD=multi): each ISA's copy of the SIMD code
    # (simd/isa_copy.sh links it into one object), and the jumps + CPUID
    ('SIMD code, scalar copy', ['isa-scalar']),
    ('SIMD code, SSE4.1 copy', ['isa-sse']),
    ('SIMD code, AVX2 copy', ['isa-avx2']),
    ('SIMD code, AVX-512 copy', ['isa-avx512']),
    ('ISA dispatch', ['dispatch', 'variant']),
]
GLINT_OBJ = re.compile(r'(?:libglint\.a\(([^)]+)\.o\)|/obj/(?:src|platform|simd)/([^/]+)\.o)$')


def run(cmd, **kw):
    return subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          universal_newlines=True, **kw)


def have(tool):
    return any(os.access(os.path.join(d, tool), os.X_OK) for d in os.environ.get('PATH', '').split(':'))


def file_sections(prefix, binary):
    """Names of the output sections that take file space after strip, and
    the sum of their sizes (the loaded bytes, without alignment padding)."""
    out = run([prefix + 'readelf', '-SW', binary]).stdout
    keep, total = set(), 0
    for line in out.splitlines():
        m = re.match(r'\s*\[\s*\d+\]\s+(\S+)\s+(\S+)\s+[0-9a-f]+\s+[0-9a-f]+\s+([0-9a-f]+)\s+[0-9a-f]+\s+(\S*)', line)
        if m and m.group(2) != 'NOBITS' and 'A' in m.group(4):
            keep.add(m.group(1))
            total += int(m.group(3), 16)
    return keep, total


def map_bytes(path, keep):
    """Bytes per object file (its base name; '=crt' for everything not glint's)
    in the output sections `keep`, and the zero-filled bytes (.bss, .tbss)."""
    per, zero = {}, 0
    out_sec, pending = None, None
    started = False
    sec_re = re.compile(r'^(\.\S+)(?:\s+0x[0-9a-f]+\s+0x([0-9a-f]+))?\s*$')
    in_re = re.compile(r'^ (\S+)?\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$')
    for line in open(path, errors='replace'):
        line = line.rstrip('\n')
        if not started:
            started = line.startswith('Linker script and memory map')
            continue
        m = sec_re.match(line)
        if m:
            out_sec, pending = m.group(1), None
            if out_sec in ('.bss', '.tbss') and m.group(2):
                zero += int(m.group(2), 16)
            continue
        if re.match(r'^ (\.\S+|COMMON)$', line):
            pending = line.strip()
            continue
        m = in_re.match(line)
        if not m or out_sec not in keep:
            continue
        name = m.group(1) or pending
        pending = None
        if not name or name == '*fill*':
            continue
        size = int(m.group(3), 16)
        if size == 0:
            continue
        g = GLINT_OBJ.search(m.group(4).strip())
        if g:
            obj = g.group(1) or g.group(2)
        elif re.match(r'\.(text|rodata|data|eh_frame$|ARM\.ex|init|fini|tdata|gcc_except|sdata|srodata)', out_sec):
            obj = '=crt'
        else:
            continue   # tables the linker makes (.dynsym, .plt, .got, .rela.*, .eh_frame_hdr): credited to crt1.o
        per[obj] = per.get(obj, 0) + size
    return per, zero


def measure(name, build_first):
    margs, prefix = TARGETS[name]
    if not have(prefix + 'gcc'):
        return None, '%sgcc not installed' % prefix
    if not have(prefix + 'strip'):
        return None, '%sstrip not installed' % prefix
    r = run(['make', '-s'] + margs + ['print-build'])
    if r.returncode != 0:
        return None, 'make print-build failed: ' + r.stderr.strip()[:200]
    build = r.stdout.strip()
    if build_first:
        r = run(['make', '-s', '-j2'] + margs + ['all'])
        if r.returncode != 0:
            return None, 'build failed: ' + (r.stderr.strip().splitlines() or ['?'])[-1][:200]
    binary = os.path.join(ROOT, build, 'glint')
    gmap = binary + '.map'
    if build_first and os.path.exists(binary) and (not os.path.exists(gmap) or
                                                   os.path.getmtime(gmap) < os.path.getmtime(binary) - 2):
        os.unlink(binary)   # linked before the Makefile wrote maps: link it again
        r = run(['make', '-s', '-j2'] + margs + ['all'])
        if r.returncode != 0:
            return None, 'link failed: ' + (r.stderr.strip().splitlines() or ['?'])[-1][:200]
    if not os.path.exists(binary) or not os.path.exists(gmap):
        return None, '%s not built (or without glint.map): run without --no-build' % build
    if os.path.getmtime(gmap) < os.path.getmtime(binary) - 2:
        return None, '%s is older than its binary (relink it)' % gmap
    tmp = binary + '.stripped'
    r = run([prefix + 'strip', '-o', tmp, binary])
    if r.returncode != 0:
        return None, 'strip failed: ' + r.stderr.strip()[:200]
    stripped = os.path.getsize(tmp)
    os.unlink(tmp)
    keep, loaded = file_sections(prefix, binary)
    per, zero = map_bytes(gmap, keep)
    return {'build': os.path.basename(build), 'stripped': stripped, 'loaded': loaded, 'per': per, 'zero': zero}, None


def rows(res):
    """(label, files, bytes) rows of one target; they sum to the stripped size."""
    per = dict(res['per'])
    out = []
    for label, objs in FEATURES:
        out.append((label, ' '.join(o + '.o' for o in objs), sum(per.pop(o, 0) for o in objs)))
    crt = per.pop('=crt', 0)
    out.append(('core (every other object)', ' '.join(o + '.o' for o in sorted(per)), sum(per.values())))
    out.append(('C runtime', 'crt*.o, libgcc, libc_nonshared.a; libc and libm too in a static build', crt))
    out.append(('ELF, dynamic linking, padding', 'the remainder: headers, .dynsym .plt .got .rela, '
                'segment alignment', res['stripped'] - sum(r[2] for r in out)))
    return out


def short(build):
    """The column head of a build folder: arm-linux-gnueabihf-neon -> armv7-neon."""
    return build.replace('arm-linux-gnueabihf', 'armv7').replace('-linux-gnu', '')


def main(argv):
    build_first, record, objects, names = True, False, False, []
    for a in argv:
        if a == '--objects':
            objects = True
        elif a == '--no-build':
            build_first = False
        elif a == '--record':
            record = True
        elif a in TARGETS:
            names.append(a)
        else:
            sys.stderr.write('size.py: unknown argument %s (targets: %s)\n' % (a, ' '.join(TARGETS)))
            return 2
    names = names or DEFAULT
    results = []
    for n in names:
        res, why = measure(n, build_first)
        if res is None:
            print('%s: skipped: %s' % (n, why))
        else:
            results.append((n, res))
    if not results:
        return 1
    w, lw = 15, 30
    print('%-*s' % (lw, 'bytes') + ''.join(' %*s' % (w, short(r['build'])) for _, r in results))
    print('%-*s' % (lw, 'stripped binary') + ''.join(' %*d' % (w, r['stripped']) for _, r in results))
    print('%-*s' % (lw, '  of it loaded sections') + ''.join(' %*d' % (w, r['loaded']) for _, r in results))
    cols = [rows(r) for _, r in results]
    for i, (label, files, _) in enumerate(cols[0]):
        print('%-*s' % (lw, label) + ''.join(' %*d' % (w, c[i][2]) for c in cols))
    print('%-*s' % (lw, '.bss + .tbss (not in file)') + ''.join(' %*d' % (w, r['zero']) for _, r in results))
    print()
    print('files per row (per row: the bytes the link map credits to them):')
    for label, files, _ in cols[0]:
        print('  %-28s %s' % (label, files))
    if objects:
        print()
        print('%-*s' % (lw, 'bytes per object file') + ''.join(' %*s' % (w, short(r['build'])) for _, r in results))
        for o in sorted(set().union(*(r['per'] for _, r in results)) - {'=crt'}):
            print('%-*s' % (lw, o + '.o') + ''.join(' %*d' % (w, r['per'].get(o, 0)) for _, r in results))
    if record:
        old = {}
        if os.path.exists(BUDGET):
            for line in open(BUDGET):
                w_ = line.split('#')[0].split()
                if len(w_) == 3:
                    old[w_[0]] = line.rstrip('\n')
        for n, res in results:
            margs, prefix = TARGETS[n]
            ver = run([prefix + 'gcc', '-dumpfullversion']).stdout.strip()
            old[res['build']] = '%-28s %9d %9d   # stripped %d, loaded %d, + 5 %%; %sgcc %s' % (
                res['build'], int(res['stripped'] * MARGIN), int(res['loaded'] * MARGIN), res['stripped'],
                res['loaded'], prefix, ver)
        with open(BUDGET, 'w') as f:
            f.write('# size-budget.txt - the most bytes glint may take per build folder: the\n'
                    '# stripped file, and its loaded sections (the same without alignment\n'
                    '# padding: aarch64 files grow in 64 KiB steps, the linker aligning segments\n'
                    '# to its largest page size). tests/cli_size.sh fails a build past either.\n'
                    '# Written by `python3 tests/size.py --record TARGET...`: the sizes measured\n'
                    '# then + 5 %. Raise a line only on purpose, and say in the commit what grew.\n'
                    '# folder                     stripped    loaded\n')
            for k in sorted(old):
                f.write(old[k] + '\n')
        print('recorded: ' + ', '.join(res['build'] for _, res in results) + ' in tests/size-budget.txt')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))

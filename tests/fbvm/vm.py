#!/usr/bin/env python3
"""vm.py - boot the framebuffer test VM, wait for glint, take a screendump.

vm.py OUTDIR TIMEOUT QEMU-COMMAND... : starts QEMU with a serial log and a
monitor socket in OUTDIR, waits for "GLINT-FB-RC" on the serial console,
asks the monitor for `screendump OUTDIR/screen.ppm`, quits QEMU. Prints the
serial lines that start with GLINT-FB. Exit 0 when the screendump exists."""
import os
import socket
import subprocess
import sys
import time

out, timeout, cmd = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
serial = os.path.join(out, "serial.log")
mon = os.path.join(out, "mon.sock")
for p in (serial, mon, os.path.join(out, "screen.ppm")):
    if os.path.exists(p):
        os.remove(p)
cmd += ["-serial", "file:" + serial, "-monitor", "unix:%s,server,nowait" % mon]
qemu = subprocess.Popen(cmd, stdin=subprocess.DEVNULL)
start, done = time.time(), False
try:
    while time.time() - start < timeout and qemu.poll() is None:
        time.sleep(0.5)
        if os.path.exists(serial) and b"GLINT-FB-RC" in open(serial, "rb").read():
            done = True
            break
    if done:
        time.sleep(1.0)  # let the display refresh once more
        s = socket.socket(socket.AF_UNIX)
        s.connect(mon)
        s.settimeout(10)

        def command(c):
            s.sendall(c.encode() + b"\n")
            time.sleep(1.0)
            try:
                return s.recv(65536)
            except socket.timeout:
                return b""

        command("")
        command("screendump " + os.path.join(out, "screen.ppm"))
        command("quit")
        s.close()
    qemu.wait(timeout=30)
except Exception as ex:  # report and clean up whatever happened
    print("vm.py: %s" % ex)
finally:
    if qemu.poll() is None:
        qemu.kill()
        qemu.wait()
if os.path.exists(serial):
    for line in open(serial, "rb").read().decode("utf-8", "replace").splitlines():
        if "GLINT" in line or "glint" in line:
            print(line.strip())
if not done:
    print("vm.py: no GLINT-FB-RC on the serial console within %g s" % timeout)
sys.exit(0 if os.path.exists(os.path.join(out, "screen.ppm")) else 1)

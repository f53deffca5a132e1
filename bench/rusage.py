#!/usr/bin/env python3
"""Runs a command and prints its CPU time (user + system, of it and its children) and wall time
in seconds, to the microsecond: GNU time prints hundredths, too coarse for conversions that take
a tenth of a second.

usage: bench/rusage.py OUT_FILE COMMAND [ARG...]   (writes "cpu wall" to OUT_FILE; the command's
       own output is discarded; exits with the command's status)
"""
import resource
import subprocess
import sys
import time

if len(sys.argv) < 3 or sys.argv[1] in ("-h", "--help"):
    print(__doc__.strip())
    sys.exit(0 if len(sys.argv) > 1 else 2)
# The difference of the children's times around the run: the interpreter's own start may have
# run children already.
before = resource.getrusage(resource.RUSAGE_CHILDREN)
start = time.perf_counter()
done = subprocess.run(sys.argv[2:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
wall = time.perf_counter() - start
after = resource.getrusage(resource.RUSAGE_CHILDREN)
cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
with open(sys.argv[1], "w") as out:
    out.write(f"{cpu:.6f} {wall:.6f}\n")
if done.returncode:
    sys.stderr.write(done.stderr.decode(errors="replace")[-2000:])
sys.exit(done.returncode)

#!/usr/bin/env python3
"""Writes a G-code program of N motion blocks for the gcode benchmark (bench/run_gcode.sh):
a pocket cleared in passes inside +-40 mm of the origin, lines and I J K arcs alternating,
every block safe on robots/seed_gough_machine.ivm.  Usage: gen_gcode.py N > prog.ngc"""
import sys

n = int(sys.argv[1])
print("%%\n(benchmark program: %d motion blocks)\nG21 G90 G17 G94\nG0 X0 Y0 Z5" % n)
print("G1 Z-1 F600")
blocks = 2
x, y, step = -30.0, -30.0, 0
while blocks < n:
    # a line across the pocket, then a half-circle turn of radius 2 mm to the next row
    tx = 30.0 if step % 2 == 0 else -30.0
    print("G1 X%.3f Y%.3f" % (tx, y))
    blocks += 1
    if blocks >= n:
        break
    ny = y + 4.0
    if ny > 30.0:
        ny = -30.0
        print("G1 X%.3f Y%.3f" % (tx, ny))
    else:
        print("%s X%.3f Y%.3f I0 J2" % ("G3" if step % 2 == 0 else "G2", tx, ny))
    blocks += 1
    y = ny
    step += 1
print("G0 Z5\nM2\n%")

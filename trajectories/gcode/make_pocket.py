#!/usr/bin/env python3
"""Writes the example programs of trajectories/gcode/ (run from that folder):
pocket.ngc       a rectangular pocket 70 x 50 mm around the program origin, cleared in
                 rings with rounded corners (lines, R arcs and I J K arcs) at four depths,
                 a helical entry, a finishing circle; one retract too high for the seed
                 machine (robots/seed_gough_machine.ivm): its legs overrun their stroke
pocket_safe.ngc  the same with that retract at a safe height.
The programs are committed; this script documents how they were made."""

RETRACT_BAD, RETRACT_SAFE = 240.0, 50.0


def pocket(retract, title):
    out = []
    n = [0]

    def block(text):
        n[0] += 10
        out.append("N%d %s" % (n[0], text))

    out.append("G21 G17 G90 G94 G40 G49 G80 G54 (mm, XY plane, absolute, feed per minute)")
    block("S12000 M3")
    block("G0 Z10")
    block("G0 X3 Y0")
    # helical entry around (0, 0): three turns of radius 3 mm down to Z-3
    block("G3 X3 Y0 Z-3 I-3 J0 P3 F300")
    for depth_index, depth in enumerate([-3.0, -6.0, -9.0, -12.0]):
        if depth_index:
            block("G1 X3 Y0 F600")
            block("G3 X3 Y0 Z%.1f I-3 J0 F300" % depth)  # one helix turn per level
        for ring in range(1, 8):
            w, h, r = 5.0 * ring, 3.5 * ring, 2.0  # half sizes and corner radius
            block("G1 X%.3f Y%.3f F900" % (w, -h + r))
            block("G1 Y%.3f" % (h - r))
            block("G3 X%.3f Y%.3f R%.3f" % (w - r, h, r))          # R arc
            block("G1 X%.3f" % (-w + r))
            block("G3 X%.3f Y%.3f I0 J%.3f" % (-w, h - r, -r))      # I J K arc
            block("G1 Y%.3f" % (-h + r))
            block("G3 X%.3f Y%.3f R%.3f" % (-w + r, -h, r))
            block("G1 X%.3f" % (w - r))
            block("G3 X%.3f Y%.3f I0 J%.3f" % (w, -h + r, r))
        if depth_index == 1:
            block("G0 Z%.1f (tool check: retract)" % retract)
            block("G4 P2")
            block("G0 Z2")
            block("G1 X%.3f Y%.3f Z%.1f F300" % (35.0, -24.5 + 2.0, depth))
        block("G1 X3 Y0 F900")
    # finishing pass: a circle of radius 20 mm in 72 straight segments, then an I J K circle
    import math
    block("G1 X20 Y0 F600")
    for k in range(1, 73):
        a = 2 * math.pi * k / 72
        block("G1 X%.4f Y%.4f" % (20 * math.cos(a), 20 * math.sin(a)))
    block("G2 X20 Y0 I-20 J0")
    block("G0 Z10")
    block("M5")
    block("M30")
    return out


def write(path, retract, title, note):
    body = pocket(retract, title)
    line = 3 + next(i for i, l in enumerate(body, 1) if "(tool check" in l)
    lines = ["%", "(%s)" % title, note % line] + body + ["%"]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return line


if __name__ == "__main__":
    line = write("pocket.ngc", RETRACT_BAD, "pocket 70 x 50 mm, 4 levels of 3 mm: VIOLATED on seed_gough_machine",
                 "(the tool check retract G0 Z240 at line %d is too high: the seed machine's legs overrun 0.95 m)")
    print("pocket.ngc: the retract is at line", line)
    write("pocket_safe.ngc", RETRACT_SAFE, "pocket 70 x 50 mm, 4 levels of 3 mm: safe on seed_gough_machine",
          "(the same program with the tool check retract at Z50, line %d)")

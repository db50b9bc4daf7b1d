#!/usr/bin/env python3
"""Writes a shop-style G-code program of exactly N motion blocks (as `ivmotion gcode` counts
them: every piece the reader gives, a canned cycle's moves and dwells, a G28's two moves, zero
length moves included) for the whole-program benchmark (bench/run_gcode_programs.sh) on
robots/seed_gough_machine.ivm.

  gen_gcode_shop.py N [--violated FRACTION] [--stats] > prog.ngc

The program is short text that runs long: a header (modes, T1 M6 G43 H1, spindle), then a
`while` loop over the parts of a pallet, each part machined by the subroutine o<part>
(tool changes, a 4 x 3 grid of G81 holes, G99 then G98, with L repeats in G91; four G83 peck
holes, Q2.5; three G82 spot faces with P0.5 dwells; a rounded-rectangle pocket contour in the
subroutine o<contour>, called in a `while` loop of 6 passes, #<depth> = [#<pass> * -0.5]),
then a chamfer contour (o<chamfer>, a `repeat` loop of G1 segments) that brings the count to
N exactly, and G28 (G91 G28 Z0, G28 X0 Y0) at the end.  A part is 187 blocks.

Where the blocks overrun (seed machine, tool 1 = 50 mm, G54 at the program origin): the legs
overrun 0.95 m above machine Z of about 228 mm at X = Y = 0 and 213 to 215 mm at X, Y = +-40 mm
(found by dwells every 0.5 mm).  Each part sits on a station of the fixture, G55 with
G10 L2 P2 Z<station height>: 0 mm (machine Z 40 .. 100 mm: every block safe), 150 mm (the cuts
stay at or below machine Z 202, the 50 mm clearance plane is at 250: the cycles' approaches and
G98 retracts, the pocket's approaches, plunges and retracts overrun, 49 of the part's 187
blocks) or 250 mm (everything overruns, 187 of 187).  With --violated F the generator picks how
many parts go on each high station (and how many chamfer segments on the 250 mm one) so that the
violated blocks are round(F * N) as closely as it can, and the G-code spreads them evenly over
the pallet with integer Bresenham expressions (FIX[i * k / parts]).  No block comes within
10 mm of the overrun band, so each block is plainly safe or violated; --stats prints the
expected counts on stderr.
"""
import argparse
import sys
from fractions import Fraction

PART_BLOCKS = 187
CLEAR = 50.0           # program clearance plane (G55 / G54 frame), mm
TOOL = 50.0            # machine_tool_table_1: G43 H1 adds it to Z
LOW, HIGH = 150, 250   # the two raised stations (G55 Z)
SAFE_MAX, VIOLATED_MIN = 205.0, 240.0   # machine Z: at most (safe) / at least (violated)


def part_blocks(riser):
    """The machine-Z top of each block of o<part> on a station `riser` mm high (mirrors the
    G-code below and gcode/cycles.cpp's expansion)."""
    z = lambda p: p + riser + TOOL
    g54 = CLEAR + TOOL
    tops = [max(g54, z(CLEAR))]                      # G55 G0 X-24 Y-16 Z_clear from G54
    # op 1: G81, rows 1 and 2 under G99 (back to R2), row 3 under G98 (back to Z50)
    tops += [z(CLEAR), z(CLEAR), z(2), z(2)]          # first hole: XY at Z50, down to R, feed, to R
    tops += [z(2), z(2), z(2)] * 3                    # G91 X16 L3
    tops += [z(2), z(2), z(2)]                        # row 2, first hole
    tops += [z(2), z(2), z(2)] * 3
    tops += [z(CLEAR), z(CLEAR), z(2), z(CLEAR)]      # row 3 under G98: up to Z50 on the way
    tops += [z(CLEAR), z(CLEAR), z(2), z(CLEAR)] * 3
    # op 2: G83 four holes, R2 Q2.5 to Z-10: 4 pecks of 3 moves, then the last feed and out
    for _ in range(4):
        tops += [z(CLEAR), z(CLEAR)] + [z(2)] * 12 + [z(2), z(CLEAR)]
    # op 3: G82 three holes under G99, from Z50
    tops += [z(CLEAR), z(CLEAR), z(2), z(-2), z(2)]
    tops += [z(2), z(2), z(-2), z(2)] * 2
    # op 4: up to the clearance plane, 6 passes of o<contour>, back to G54's plane
    tops += [z(CLEAR)]
    for _ in range(6):
        tops += [z(CLEAR), z(CLEAR)] + [z(0)] * 8 + [z(CLEAR)]
    tops += [max(g54, z(CLEAR))]
    assert len(tops) == PART_BLOCKS, len(tops)
    return tops


def chamfer_blocks(riser, segments):
    z = lambda p: p + riser + TOOL
    g54 = CLEAR + TOOL
    return [max(g54, z(CLEAR)), z(CLEAR)] + [z(-1)] * segments + [max(g54, z(CLEAR))]


def violated(tops):
    for t in tops:
        assert t <= SAFE_MAX or t >= VIOLATED_MIN, t
    return sum(t >= VIOLATED_MIN for t in tops)


HEADER = """%%
(Shop program for the ivmotion benchmark, bench/tools/gen_gcode_shop.py %(n)d --violated %(f)s)
(%(n)d motion blocks; %(parts)d parts of 187 blocks on a pallet, then a chamfer, then G28.)
(Stations, G55 Z: 0 mm for the parts that fit, %(low)d mm and %(high)d mm for the ones the legs)
(cannot reach: %(nlow)d parts on the %(low)d mm station, %(nhigh)d on the %(high)d mm one.)
(Expected: %(viol)d violated blocks of %(n)d.)

o<contour> sub
  (one pass round a 50 x 30 mm rounded rectangle at Z#1, retract to Z#2)
  G0 X-20 Y-15
  G1 Z#1 F200
  G1 X20 F600
  G3 X25 Y-10 I0 J5
  G1 Y10
  G3 X20 Y15 I-5 J0
  G1 X-20
  G3 X-25 Y10 I0 J-5
  G1 Y-10
  G3 X-20 Y-15 I5 J0
  G0 Z#2
o<contour> endsub

o<part> sub
  (#1: the height of the part's station, G55's Z)
  G10 L2 P2 Z#1
  G55
  T1 M6 (centre drill)
  G43 H1
  G0 X-24 Y-16 Z#<_clear>
  G99 G81 X-24 Y-16 Z-3 R2 F150
  G91 X16 Z-5 R-48 L3
  G90 X-24 Y0 Z-3 R2
  G91 X16 Z-5 R-48 L3
  G98 G90 X-24 Y16 Z-3 R2
  G91 X16 Z-5 R-48 L3
  G90 G80
  T1 M6 (drill 6.8)
  G43 H1
  G98 G83 X20 Y20 Z-10 R2 Q2.5 F100
  X-20
  Y-20
  X20
  G80
  T1 M6 (spot face)
  G43 H1
  G99 G82 X-12 Y-28 Z-2 R2 P0.5 F120
  X0
  X12
  G80
  T1 M6 (end mill 8)
  G43 H1
  G0 Z#<_clear>
  #<pass> = 1
  o110 while [#<pass> LE #<_passes>]
    #<depth> = [#<pass> * -0.5]
    o<contour> call [#<depth>] [#<_clear>]
    #<pass> = [#<pass> + 1]
  o110 endwhile
  G54 G0 Z#<_clear>
o<part> endsub

o<chamfer> sub
  (#1: the station's height, #2: segments of the 30 mm circle, 7.5 degrees each)
  G10 L2 P2 Z#1
  G55
  G0 X30 Y0 Z#<_clear>
  G1 Z-1 F300
  #<k> = 1
  o210 repeat [#2]
    G1 X[30 * COS[#<k> * 7.5]] Y[30 * SIN[#<k> * 7.5]]
    #<k> = [#<k> + 1]
  o210 endrepeat
  G54 G0 Z#<_clear>
o<chamfer> endsub

G21 G17 G40 G49 G80 G90 G94 G54 G64 P0.02
T1 M6
G43 H1
S6000 M3 M8
#<_clear> = %(clear)g
#<_passes> = 6
#<_parts> = %(parts)d
#<_nviol> = %(nviol)d
#<_nhigh> = %(nhigh)d
#<_nvd> = %(nvd)d
G0 X0 Y0 Z#<_clear>
#<i> = 0
o100 while [#<i> LT #<_parts>]
  (part i goes on a raised station when the Bresenham count of raised parts steps)
  #<nv> = [FIX[#<i> * #<_nviol> / #<_parts>]]
  #<v> = [FIX[[#<i> + 1] * #<_nviol> / #<_parts>] - #<nv>]
  #<b> = [FIX[[#<nv> + 1] * #<_nhigh> / #<_nvd>] - FIX[#<nv> * #<_nhigh> / #<_nvd>]]
  o<part> call [#<v> * [%(low)d + #<b> * %(step)d]]
  #<i> = [#<i> + 1]
o100 endwhile
o<chamfer> call [%(chst)d] [%(padv)d]
o<chamfer> call [0] [%(pads)d]
G91 G28 Z0
G28 X0 Y0
G90
M5 M9
M30
%%
"""

HEADER_BLOCKS, TAIL_BLOCKS, CHAMFER_FIXED = 1, 4, 2 * 3


def plan(n, fraction):
    """parts, raised parts, parts on the high station, chamfer segments high / low, violated."""
    rest = n - HEADER_BLOCKS - TAIL_BLOCKS - CHAMFER_FIXED
    if rest < 0:
        sys.exit("gen_gcode_shop.py: N must be at least %d" % (n - rest))
    parts, pad = divmod(rest, PART_BLOCKS)
    a = violated(part_blocks(LOW))
    b = violated(part_blocks(HIGH))
    assert violated(part_blocks(0)) == 0
    target = round(fraction * n)
    best = None
    for nhigh in range(parts + 1):
        for nlow in {max(0, min(parts - nhigh, (target - nhigh * b) // a + d)) for d in (0, 1)}:
            base = nlow * a + nhigh * b
            # the chamfer on the high station is violated whole: its 3 fixed blocks and padv
            choices = [(False, 0, base)] + [(True, k, base + 3 + k)
                                           for k in {0, pad, max(0, min(pad, target - base - 3))}]
            for high_chamfer, padv, v in choices:
                key = (abs(v - target), abs(nlow - nhigh), padv)
                if best is None or key < best[0]:
                    best = (key, nlow, nhigh, padv, v, high_chamfer)
    _, nlow, nhigh, padv, v, high_chamfer = best
    return parts, nlow, nhigh, padv, pad - padv, v, high_chamfer


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("n", type=int)
    ap.add_argument("--violated", type=Fraction, default=Fraction(0), metavar="FRACTION",
                    help="fraction of the blocks that overrun a leg: 0.6667, 2/3, ...")
    ap.add_argument("--stats", action="store_true", help="print the expected counts on stderr")
    args = ap.parse_args()
    if not 0 <= args.violated <= 1:
        sys.exit("gen_gcode_shop.py: --violated takes a fraction in [0, 1]")
    parts, nlow, nhigh, padv, pads, v, high_chamfer = plan(args.n, args.violated)
    nviol = nlow + nhigh
    # check the count and the violated blocks by running the same Bresenham steps here
    tops = [CLEAR + TOOL]
    for i in range(parts):
        nv = i * nviol // parts
        vi = (i + 1) * nviol // parts - nv
        bi = (nv + 1) * nhigh // max(nviol, 1) - nv * nhigh // max(nviol, 1)
        tops += part_blocks(vi * (LOW + bi * (HIGH - LOW)))
    tops += chamfer_blocks(HIGH if high_chamfer else 0, padv) + chamfer_blocks(0, pads)
    tops += [CLEAR + TOOL, 0, 0, 0]                      # G91 G28 Z0, G28 X0 Y0
    assert len(tops) == args.n, (len(tops), args.n)
    assert violated(tops) == v, (violated(tops), v)
    sys.stdout.write(HEADER % dict(
        n=args.n, f=str(args.violated), parts=parts, low=LOW, high=HIGH, chst=HIGH if high_chamfer else 0,
        step=HIGH - LOW, nlow=nlow, nhigh=nhigh, viol=v, clear=CLEAR, nviol=nviol,
        nvd=max(nviol, 1), padv=padv, pads=pads))
    if args.stats:
        print("%d blocks: %d parts (%d on the %d mm station, %d on the %d mm one), chamfer %d + %d "
              "segments; %d violated (%.4f)" % (args.n, parts, nlow, LOW, nhigh, HIGH, padv, pads, v,
                                                v / args.n), file=sys.stderr)


if __name__ == "__main__":
    main()

# ivmotion's LinuxCNC front end (gcode/linuxcnc_frontend.hpp): runs a G-code
# program through LinuxCNC's own interpreter, the Python module `gcode` of
# package linuxcnc-uspace (the one LinuxCNC's preview uses), and prints its
# motions, one a line, in the machine frame in millimetres and degrees, for
# `ivmotion gcode --interpreter linuxcnc` to verify. Run by ivmotion in a
# process of its own:
#
#   python3 -I -c SCRIPT PROGRAM TOOLS.tbl PARAMS.var
#
# with HOME a private folder (LinuxCNC 2.9 keeps its tool table in
# $HOME/.tool.mmap) and, when the user gave one, INI_FILE_NAME their ini
# (its [RS274NGC] settings: SUBROUTINE_PATH, FEATURES, remaps). TOOLS.tbl
# and PARAMS.var are private copies in inches: the module's machine works in
# inches (its canon layer hands every length over in inches), and LinuxCNC's
# interpreter writes its parameter file back when it ends.
#
# Output, floats with 17 significant digits:
#   T line x y z a b c                  a traverse to the machine point
#   F line units rate x y z a b c       a feed (units 20 or 21; rate below)
#   A line units rate plane turn ex ey ez cx cy cz a b c
#                                       an arc to (ex, ey, ez) about the
#                                       centre (cx, cy, cz) (its normal
#                                       coordinate the start's), turn > 0
#                                       counterclockwise seen from the
#                                       plane's normal, |turn| its turns
#   D line seconds                      a dwell
#   E line message                      LinuxCNC's interpreter stopped here
#   END line                            the program ended
# The rate: in G94 the feed in program units (degrees) per minute, as
# "G94:F"; in G93 the feed the interpreter set, program units per minute, as
# "G93:R".

import ctypes
import os
import sys

MM = 25.4
SPLINES = (50, 51, 52, 53)  # G5, G5.1, G5.2, G5.3 (LinuxCNC's tenths)
SYNCHRONISED = (330, 331, 760)  # G33, G33.1, G76
REFUSED = ("unsupported with --interpreter linuxcnc: splines (G5, G5.1, G5.2), which LinuxCNC's Python module "
           "draws as a polyline, not the path the machine runs",
           "unsupported: spindle-synchronised motion (G33, G33.1, G76), timed by the spindle, not by a feed")


def fmt(x):
    return repr(float(x))


class Canon:
    """The callbacks of LinuxCNC's gcode module: it calls them with the
    canonical motions of the program (program coordinates, inches) and the
    offsets that map them to the machine."""

    parameter_file = ""

    def __init__(self, out, parameter_file, tools):
        self.out = out
        self.parameter_file = parameter_file
        self.tools = tools  # LinuxCNC's tool data (ToolData)
        self.line = 0
        self.units = 21
        self.feed_mode = 940
        self.rate = 0.0  # as the canon layer reports it (inches or degrees per minute)
        self.plane = 1
        self.g5x = [0.0] * 9
        self.g92 = [0.0] * 9
        self.tool = [0.0] * 9
        self.rotation = 0.0  # degrees, G10 L2 R
        self.position = None  # the machine point last reached (mm, degrees)
        self.prelude = True  # before the first traverse, the prelude's
        self.stale = None  # why the module's position is not the machine's (mark_stale)
        self.error = None  # why a callback refused the program
        self.motion_mode = 800
        self.motion_units = 21  # the units of the last straight motion
        self.prelude_units = 21  # the prelude's (main)

    # ---- state ---------------------------------------------------------------

    def next_line(self, linecode):
        # The motion mode a line leaves is seen at the next one: the module
        # draws splines (G5, G5.1, G5.2) and spindle-synchronised moves (G33,
        # G76) as polylines of straight feeds, which are not the path the
        # machine runs (in the program itself they are refused before it runs:
        # unsupported_codes).
        if linecode.motion_mode in SPLINES + SYNCHRONISED:
            self.line = linecode.sequence_number
            raise self.refuse(REFUSED[linecode.motion_mode in SYNCHRONISED])
        self.line = linecode.sequence_number
        self.units = linecode.units // 10
        self.feed_mode = linecode.feed_mode
        self.motion_mode = linecode.motion_mode

    # The module re-reads the position after a tool change from the last
    # straight motion's numbers (its canon layer keeps no other): after an
    # arc, or once the offsets or the units changed, that is not where the
    # machine is, and LinuxCNC's own machine would go elsewhere than the
    # module says. Such a tool change is refused (change_tool), not guessed.
    def refuse(self, why):
        # The module turns a callback's exception into its own message: the
        # reason is kept here for main.
        self.error = why
        return RuntimeError(why)

    def mark_stale(self, why):
        if self.stale is None:
            self.stale = why

    def set_g5x_offset(self, index, *v):
        if list(v) != self.g5x:
            self.mark_stale("a change of work offset")
        self.g5x = list(v)

    def set_g92_offset(self, *v):
        if list(v) != self.g92:
            self.mark_stale("a change of G92 offset")
        self.g92 = list(v)

    def tool_offset(self, *v):
        if list(v) != self.tool:
            self.mark_stale("a change of tool length offset")
        self.tool = list(v)

    def set_xy_rotation(self, t):
        if t != self.rotation:
            self.mark_stale("a rotation of the coordinate system")
        self.rotation = t

    def set_plane(self, plane):
        self.plane = plane

    def set_feed_rate(self, rate):
        self.rate = rate

    def set_feed_mode(self, mode):
        pass

    def set_traverse_rate(self, rate):
        pass

    def change_tool(self, pocket):
        if self.stale is None and self.units != self.motion_units:
            self.stale = "a change of units"
        if self.stale is not None:
            raise self.refuse(
                "a tool change after %s with no straight move since: LinuxCNC's Python module loses the "
                "machine's position there (put a G0 or G1 before the M6, or use the built-in reader)" % self.stale)
        # As LinuxCNC's tool changer (non-random) does: the tool of the
        # pocket goes in the spindle, index 0, where G43 without H reads it.
        self.tools.load_spindle(pocket)

    def comment(self, text):
        pass

    def message(self, text):
        pass

    def user_defined_function(self, num, arg1, arg2):
        pass

    def straight_probe(self, *v):
        raise self.refuse("probing (G38) moves to where a probe trips: not a path to verify")

    def rigid_tap(self, *v):
        raise self.refuse("rigid tapping (G33.1) is spindle-synchronised motion: not a path to verify")

    def get_tool(self, index):
        # The interpreter asks a tool's numbers by its index in LinuxCNC's
        # tool data (0: the tool in the spindle), where G10 L1 / L10 / L11
        # change them too: read there.
        entry = self.tools.get(index)
        if entry is None:
            return (-1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0)
        return entry

    def get_axis_mask(self):
        return 0x3F  # X Y Z A B C

    def get_external_length_units(self):
        return 1.0 / MM

    def get_external_angular_units(self):
        return 1.0

    def get_block_delete(self):
        return False

    def check_abort(self):
        return False

    # ---- the machine frame -----------------------------------------------------

    def machine(self, v):
        """Program coordinates (9 axes, inches and degrees) to the machine
        frame, as LinuxCNC's canon layer does: G92, then the rotation about
        Z, then the work offset and the tool offset; lengths to mm."""
        p = [v[k] + self.g92[k] for k in range(9)]
        if self.rotation:
            import math
            t = math.radians(self.rotation)
            c, s = math.cos(t), math.sin(t)
            p[0], p[1] = p[0] * c - p[1] * s, p[0] * s + p[1] * c
        p = [p[k] + self.g5x[k] + self.tool[k] for k in range(9)]
        return [p[0] * MM, p[1] * MM, p[2] * MM, p[3], p[4], p[5]]

    def rate_text(self):
        if self.feed_mode == 930:
            return "G93:" + fmt(self.rate * MM if self.units == 21 else self.rate)
        return "G94:" + fmt(self.rate * MM if self.units == 21 else self.rate)

    def write(self, *fields):
        self.out.write(" ".join(str(f) for f in fields) + "\n")

    # ---- motions ----------------------------------------------------------------

    def straight_traverse(self, *v):
        self.stale = None
        self.motion_units = self.units  # (the prelude's: below)
        m = self.machine(v)
        if self.prelude:  # the move to the machine's origin (main): not the program's
            self.prelude = False
            self.motion_units = self.prelude_units
        else:
            self.write("T", self.line, *map(fmt, m))
        self.position = m

    def straight_feed(self, *v):
        self.stale = None
        self.motion_units = self.units
        m = self.machine(v)
        self.write("F", self.line, self.units, self.rate_text(), *map(fmt, m))
        self.position = m

    def arc_feed(self, first_end, second_end, first_axis, second_axis, rotation, axis_end, a, b, c, u, v, w):
        if self.rotation and self.plane != 1:
            raise self.refuse("an arc outside the XY plane in a rotated coordinate system")
        # The plane's (first, second, normal) axes, by LinuxCNC's plane
        # numbers (CANON_PLANE_XY 1, _YZ 2, _XZ 3): G17 X Y Z, G19 Y Z X, G18 Z X Y.
        order = {1: (0, 1, 2), 2: (1, 2, 0), 3: (2, 0, 1)}[self.plane]
        end = [0.0] * 9
        end[order[0]], end[order[1]], end[order[2]] = first_end, second_end, axis_end
        end[3], end[4], end[5], end[6], end[7], end[8] = a, b, c, u, v, w
        centre = list(end)
        centre[order[0]], centre[order[1]] = first_axis, second_axis
        self.mark_stale("an arc")  # the module keeps no arc's end as its position
        m = self.machine(end)
        mc = self.machine(centre)
        # The centre's normal coordinate is the start's (the arc turns in the
        # plane through its start).
        if self.position is not None:
            mc[order[2]] = self.position[order[2]]
        plane = {1: "xy", 2: "yz", 3: "zx"}[self.plane]
        self.write("A", self.line, self.units, self.rate_text(), plane, rotation, *map(fmt, m[:3]),
                   *map(fmt, mc[:3]), *map(fmt, m[3:]))
        self.position = m

    def dwell(self, seconds):
        self.write("D", self.line, fmt(seconds))


class CanonToolTable(ctypes.Structure):
    # LinuxCNC's struct CANON_TOOL_TABLE (emctool.h): tool, pocket, the
    # offsets of 9 axes, diameter, front and back angles, orientation.
    _fields_ = [("toolno", ctypes.c_int), ("pocketno", ctypes.c_int), ("offset", ctypes.c_double * 9),
                ("diameter", ctypes.c_double), ("frontangle", ctypes.c_double), ("backangle", ctypes.c_double),
                ("orientation", ctypes.c_int)]


class ToolData:
    """LinuxCNC 2.9 keeps its tool table in a shared file that the running
    machine creates; standalone, this process creates it (in its private
    HOME) and loads the table into it, as LinuxCNC's rs274 does. The
    interpreter finds a tool's index there, changes it there (G10 L1), and
    asks its numbers through the canon layer (Canon.get_tool)."""

    def __init__(self, path):
        self.lib = ctypes.CDLL("libtooldata.so.0")
        self.lib._Z17tool_mmap_creatorPK13EMC_TOOL_STATi(None, 0)
        if self.lib._Z13tooldata_loadPKcPPc(ctypes.c_char_p(path.encode()), None) != 0:
            raise RuntimeError("LinuxCNC could not read the tool table")
        self.get_entry = self.lib._Z12tooldata_getP16CANON_TOOL_TABLEi
        self.get_entry.argtypes = [ctypes.POINTER(CanonToolTable), ctypes.c_int]
        self.put_entry = self.lib._Z12tooldata_put16CANON_TOOL_TABLEi
        self.put_entry.argtypes = [CanonToolTable, ctypes.c_int]

    def load_spindle(self, pocket):
        t = CanonToolTable()
        if pocket > 0 and self.get_entry(ctypes.byref(t), pocket) == 0:
            self.put_entry(t, 0)

    def get(self, index):
        t = CanonToolTable()
        if self.get_entry(ctypes.byref(t), index) != 0:  # IDX_OK is 0
            return None
        return (t.toolno, *[float(x) for x in t.offset], t.diameter, t.frontangle, t.backangle, t.orientation)


def unsupported_codes(path):
    """The first line of the program with a spline or a spindle-synchronised
    motion code, and why it is refused; None when there is none."""
    import re
    code = re.compile(r"G\s*0*(\d+(?:\.\d+)?)")
    with open(path, errors="replace") as f:
        for number, line in enumerate(f, 1):
            text = re.sub(r"\([^)]*\)", "", line.split(";")[0]).upper().replace(" ", "")
            for c in code.findall(text):
                tenths = round(float(c) * 10)
                if tenths in SPLINES + SYNCHRONISED:
                    return number, REFUSED[tenths in SYNCHRONISED]
    return None


def header_modes(path):
    """The units and the coordinate system the program sets before its
    first motion (G20 / G21, G54 .. G59.3), for the prelude (main)."""
    import re
    units, system = "G21", ""
    code = re.compile(r"G\s*0*(\d+(?:\.\d+)?)")
    with open(path, errors="replace") as f:
        for line in f:
            text = re.sub(r"\([^)]*\)", "", line.split(";")[0]).upper().replace(" ", "")
            if not text or text.startswith("%"):
                continue
            if text.startswith("O") or "#" in text or "[" in text:
                break  # flow or parameters: the header ends
            codes = [float(c) for c in code.findall(text)]
            for c in codes:
                if c in (20.0, 21.0):
                    units = "G%d" % c
                if c in (54.0, 55.0, 56.0, 57.0, 58.0, 59.0, 59.1, 59.2, 59.3):
                    system = "G%g" % c
            motions = (0.0, 1.0, 2.0, 3.0, 28.0, 30.0, 53.0, 73.0, 74.0, 76.0) + tuple(float(k) for k in range(81, 90))
            if any(c in motions for c in codes) or re.search(
                    r"[XYZABC]", re.sub(r"G\d+(\.\d+)?|M\d+|[NFSTHDPQRL][-+.\d]+", "", text)):
                break  # the first motion
    return units, system


def main():
    program, tools, params = sys.argv[1], sys.argv[2], sys.argv[3]
    out = sys.stdout
    try:
        import gcode
    except ImportError:
        out.write("E 0 LinuxCNC's Python module gcode is not installed (package linuxcnc-uspace)\n")
        return 0
    refused = unsupported_codes(program)
    if refused:
        out.write("E %d %s\n" % refused)
        return 0
    canon = Canon(out, params, ToolData(tools))
    try:
        # The machine at its origin, as the built-in reader has it (the
        # module's own start is the program's origin, wherever the work
        # offset puts it): a prelude moves it there, a move not reported. The
        # prelude runs in the units and coordinate system the program's header
        # sets (G21 by default: LinuxCNC starts in the units of a metric
        # machine): the module re-reads its position after a tool change
        # (M6) from the last motion's numbers, which must be in the program's
        # frame then.
        units, system = header_modes(program)
        canon.prelude_units = int(units[1:])
        result, line = gcode.parse(program, canon, units, system + " G53 G0 X0 Y0 Z0 A0 B0 C0")
    except Exception as e:  # a callback refused the program
        out.write("E %d %s\n" % (canon.line, (canon.error or str(e)).replace("\n", " ")))
        return 0
    if result > gcode.MIN_ERROR:
        out.write("E %d %s\n" % (line, gcode.strerror(result).replace("\n", " ")))
    else:
        out.write("END %d\n" % line)
    out.flush()
    return 0


sys.exit(main())

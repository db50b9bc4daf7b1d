// The planes G17, G18 and G19 (reader.hpp, Plane), tabulated once: which
// axes are a plane's first and second axis and its normal, the G code that
// selects it, the names it goes by. Arcs, canned cycles, polar coordinates,
// the evaluation of a piece, block specs, the written program and the
// LinuxCNC front end all read their axes from here.
//
// Axes are indices 0 X, 1 Y, 2 Z. (first, second, normal) is a right-handed
// frame in every plane (hence Z-X, not X-Z, for G18): an arc's positive turn
// is counterclockwise seen from the positive normal axis, as in LinuxCNC.
// An arc's centre offset along axis k is the word I, J or K ("IJK"[k]).
#pragma once

#include "gcode/reader.hpp"

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace ivm::gcode {

struct PlaneAxes {
  Plane plane;
  int g_tenths;       // the G code that selects it, in tenths (170 for G17), as LinuxCNC's #<_plane>
  const char* code;   // "G17"
  const char* name;   // "xy", "zx", "yz": the enumerator's, as the LinuxCNC front end's script writes it
  // As LinuxCNC's messages name it ("XZ plane canned cycle"): the axes in
  // X Y Z order, not the frame's.
  const char* message_name;
  std::array<int, 3> axes;  // the first, second and normal axis

  constexpr int first() const { return axes[0]; }
  constexpr int second() const { return axes[1]; }
  constexpr int normal() const { return axes[2]; }
};

// In the order of Plane's enumerators.
inline constexpr std::array<PlaneAxes, 3> kPlanes = {{
    {Plane::xy, 170, "G17", "xy", "XY", {0, 1, 2}},
    {Plane::zx, 180, "G18", "zx", "XZ", {2, 0, 1}},
    {Plane::yz, 190, "G19", "yz", "YZ", {1, 2, 0}},
}};

constexpr bool planes_in_enum_order() {
  for (std::size_t i = 0; i < kPlanes.size(); ++i)
    if (kPlanes[i].plane != static_cast<Plane>(i)) return false;
  return true;
}
static_assert(planes_in_enum_order(), "kPlanes is indexed by Plane");

constexpr const PlaneAxes& plane_axes(Plane p) { return kPlanes[static_cast<std::size_t>(p)]; }

constexpr const char* plane_code(Plane p) { return plane_axes(p).code; }

// The plane G17, G18 or G19 (in tenths) selects; nothing for another code.
constexpr std::optional<Plane> plane_of_code(int g_tenths) {
  for (const PlaneAxes& a : kPlanes)
    if (a.g_tenths == g_tenths) return a.plane;
  return std::nullopt;
}

// The plane named "xy", "zx" or "yz"; nothing for another name.
constexpr std::optional<Plane> plane_named(std::string_view name) {
  for (const PlaneAxes& a : kPlanes)
    if (name == a.name) return a.plane;
  return std::nullopt;
}

// The letter of axis k (0 .. 2) and of an arc's centre offset along it.
constexpr char axis_letter(int k) { return "XYZ"[k]; }
constexpr char centre_letter(int k) { return "IJK"[k]; }

}  // namespace ivm::gcode

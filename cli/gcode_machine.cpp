#include "cli/gcode_machine.hpp"

#include "cli/output.hpp"
#include "cli/verify.hpp"
#include "core/law.hpp"
#include "gcode/linuxcnc_files.hpp"
#include "parser/spec.hpp"

#include <fmt/core.h>

#include <cmath>
#include <filesystem>

namespace ivm::cli {

namespace {

namespace fs = std::filesystem;
using gcode::Shape;

// The tool table the machine may give: machine_tool_table_1 .. this.
constexpr int kToolTableSize = 99;

ShapeModel compile_shape(Shape shape, const std::string& machine_path, const std::vector<std::string>& only,
                         gcode::Spin spin) {
  ShapeModel m{compile_spec(gcode::block_template(shape, machine_path, spin), machine_path + " (block template)"), {}, 0};
  auto index = [&](const std::string& name) {
    const int i = m.problem.find_var("gcode_" + name);
    if (i < 0) throw std::logic_error("block template without parameter gcode_" + name);
    return static_cast<std::size_t>(i);
  };
  for (const std::string& name : gcode::parameter_names(shape)) m.params.push_back(index(name));
  m.duration = index(gcode::kDurationName);
  if (m.problem.vars[m.problem.time_var].name != gcode::kTimeName)
    throw BadOption("machine file " + machine_path + " declares its own time: the block spec gives T");
  if (!only.empty()) select_constraints(m.problem, only);
  return m;
}

// A number of the machine file for the reader (rates, tool lengths,
// offsets), or nothing when the machine does not define it: the midpoint of
// its enclosure, which must be finite (and > 0 when `positive`). The reader
// takes doubles: these numbers define the program's path and times, the
// proof is then about that path.
std::optional<double> machine_number(const Problem& p, const std::string& name, const std::string& machine,
                                     bool positive) {
  Interval x;
  try {
    x = p.enclose_constant(name);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
  if (x.is_empty() || !std::isfinite(x.lo()) || !std::isfinite(x.hi()) || (positive && !(x.lo() > 0)))
    throw BadOption("machine file " + machine + ": " + name + " must be a finite number" + (positive ? " > 0" : ""));
  return x.mid();
}

// The names of the work offsets' systems, in Options::work_offsets' order.
constexpr const char* kWorkSystems[9] = {"g54", "g55", "g56", "g57", "g58", "g59", "g59_1", "g59_2", "g59_3"};

// machine_g55_x .. machine_g55_c (mm, degrees), each 0 when not defined.
gcode::WorkOffset work_offset(const Problem& p, const std::string& system, const std::string& machine) {
  auto get = [&](const char* axis) {
    return machine_number(p, "machine_" + system + "_" + axis, machine, false).value_or(0.0);
  };
  gcode::WorkOffset o;
  o.linear = {get("x"), get("y"), get("z")};
  o.rotary = {get("a"), get("b"), get("c")};
  return o;
}

}  // namespace

// A spec file given as the machine: its `time` declaration, which a machine
// file cannot have (the block template declares the time), said at its
// place instead of the template's "the time parameter is already defined".
void refuse_spec_as_machine(const std::string& path, const std::string& text) {
  std::size_t line_no = 1;
  for (std::size_t start = 0; start < text.size(); ++line_no) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const std::size_t a = line.find_first_not_of(" \t");
    if (a == std::string::npos || line.compare(a, 4, "time") != 0) continue;
    if (a + 4 < line.size() && line[a + 4] != ' ' && line[a + 4] != '\t') continue;
    throw SpecError(path, {static_cast<int>(line_no), static_cast<int>(a) + 1},
                    "this is a trajectory spec (it declares the time), not a machine file: give --machine a file "
                    "such as robots/linuxcnc_hexapod_machine.ivm (docs/gcode.md, \"Machine files\")",
                    line);
  }
}

Machine load_machine(const std::string& path, const std::vector<std::string>& only, gcode::Spin spin) {
  refuse_spec_as_machine(path, read_input_file(path));  // a missing file is "PATH: error: ..." on its own
  Machine m;
  m.path = fs::absolute(path).lexically_normal().string();
  if (m.path.find_first_of("\"\n") != std::string::npos)
    throw BadOption("machine file '" + path + "': a path with a double quote cannot be included in a block spec");
  for (std::size_t s = 0; s < gcode::kShapes; ++s) m.shapes[s] = compile_shape(static_cast<Shape>(s), m.path, only, spin);
  const Problem& p = m.shapes[0].problem;
  auto rate = [&](const char* name) {
    const auto x = machine_number(p, name, path, true);
    if (!x) throw BadOption("machine file " + path + " defines no constant " + name + " (docs/gcode.md, \"Machine files\")");
    return *x;
  };
  m.reader_options.rapid_feed = rate("machine_rapid_feed");
  m.reader_options.rapid_rotary_feed = rate("machine_rapid_rotary_feed");
  for (int tool = 1; tool <= kToolTableSize; ++tool)
    if (const auto length = machine_number(p, fmt::format("machine_tool_table_{}", tool), path, false))
      m.reader_options.tool_lengths[tool] = *length;
  for (std::size_t k = 0; k < std::size(kWorkSystems); ++k)
    m.reader_options.work_offsets[k] = work_offset(p, kWorkSystems[k], path);
  // The positions G28 and G30 return to: machine_g28_x .. _c, machine_g30_*.
  m.reader_options.g28_home = work_offset(p, "g28", path);
  m.reader_options.g30_home = work_offset(p, "g30", path);
  return m;
}

void bind_block(ShapeModel& m, const gcode::Piece& piece, const Interval& d) {
  const std::vector<double> values = gcode::block_parameters(piece);
  // The template's placeholder bounds go with their exact spellings: the
  // optimiser ends its law at the time's (T in [0, 1] would end it at 1).
  auto set = [](Variable& v, Interval outer, Interval inner) {
    v.outer = outer;
    v.inner = inner;
    v.lo_bound = v.hi_bound = Interval::empty();
    v.lo_exact.clear();
    v.hi_exact.clear();
  };
  for (std::size_t i = 0; i < values.size(); ++i) set(m.problem.vars[m.params[i]], values[i], values[i]);
  // A duration that is no double is one real in its enclosure: a witness
  // keeps the whole enclosure (an empty inner domain), so what it certifies
  // holds for the true duration.
  set(m.problem.vars[m.duration], d, d.is_degenerate() ? d : Interval::empty());
  set(m.problem.vars[m.problem.time_var], Interval(0.0, d.hi()), Interval(0.0, d.lo()));
}

Problem folded_block(const ShapeModel& m) {
  std::vector<std::pair<std::size_t, Interval>> constants;
  for (const std::size_t v : m.params) constants.emplace_back(v, m.problem.vars[v].outer);
  constants.emplace_back(m.duration, m.problem.vars[m.duration].outer);
  return with_constants(m.problem, constants);
}

// The files a machine's block specs read besides their template: the
// machine file and what it includes.
std::vector<std::string> machine_includes(const Machine& m) {
  const std::vector<std::string>& s = m.shapes[0].problem.sources;
  return std::vector<std::string>(s.begin() + (s.empty() ? 0 : 1), s.end());
}

gcode::Options program_options(const GcodeCommand& command, gcode::Options o) {
  auto unit = [](const std::string& u) { return u == "in" ? 25.4 : 1.0; };
  if (!command.tool_table_path.empty()) {
    // A tool table replaces the machine's (LinuxCNC has one table).
    o.tool_lengths.clear();
    o.tool_diameters.clear();
    gcode::read_tool_table(command.tool_table_path, unit(command.tool_table_units), o);
  }
  if (!command.var_file_path.empty()) gcode::read_var_file(command.var_file_path, unit(command.var_file_units), o);
  for (const std::string& d : command.subroutine_path) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) throw BadOption("--subroutine-path " + d + ": not a directory");
    o.subroutine_path.push_back(d);
  }
  return o;
}

}  // namespace ivm::cli

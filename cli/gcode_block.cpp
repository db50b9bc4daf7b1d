#include "cli/gcode_block.hpp"

#include "cli/json.hpp"
#include "cli/units.hpp"
#include "gcode/block_spec.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <map>

namespace ivm::cli {

namespace {

using gcode::Piece;

std::string num(double x) { return fmt::format("{:.10g}", x); }

// Program time of the block's own instants, rounded outward (reports only).
TimeRange program_time(const Block& b, const TimeRange& local) {
  RoundingUpward up;
  return {-(-b.t0 - local.lo), b.t0 + local.hi};
}

// A share of the block in percent, with the digits that tell `lo` from `hi`.
std::pair<std::string, std::string> percents(double lo, double hi) {
  std::string a, b;
  for (int digits = 3; digits <= 9 && a == b; ++digits) {
    a = fmt::format("{:.{}g}%", lo, digits);
    b = fmt::format("{:.{}g}%", hi, digits);
  }
  return {a, b};
}

// "30% to 41% of the block" for time ranges of the block.
std::string share_of_block(const Block& b, const std::vector<TimeRange>& ranges) {
  if (!b.lasts()) return "at the block's instant";
  auto share = [&](double t) { return std::clamp(100 * t / b.d.mid(), 0.0, 100.0); };
  std::string s;
  const std::size_t shown = std::min<std::size_t>(ranges.size(), 3);
  for (std::size_t i = 0; i < shown; ++i) {
    const auto [lo, hi] = percents(share(ranges[i].lo), share(ranges[i].hi));
    s += (i ? ", " : "") + (lo == hi ? lo : lo + " to " + hi);
  }
  if (ranges.size() > shown) s += fmt::format(" (and {} more ranges)", ranges.size() - shown);
  return s + " of the block";
}

// What the report says of one constraint that is not safe: grouped with
// the block's others that fail alike (same bound, or both undefined, or
// undecided over the same share), the group's line told once.
struct Finding {
  std::string name;
  std::string key;     // what a group shares
  std::string head;    // after the names: " over {its} upper bound 0.95 m" ({its} for its / their)
  std::string detail;  // " by at least 0.0215 m"
  std::string tail;    // " at 50% of the block; violated at every instant of ..."
  double excess = 0;   // the group is told by its largest
};

Finding violation(const Problem& p, const Constraint& c, const ConstraintReport& r, const Block& b) {
  Finding f;
  f.name = r.name;
  const std::string cu = in_unit(c.unit);
  if (r.witness && r.witness->undefined) {
    f.head = " undefined";
  } else if (r.broken_bound && r.witness) {
    const bool upper = r.broken_bound == Side::Upper;
    Workspace ws(p.dag);
    forward(p.dag, r.witness->point, ws);
    const Interval bound = ws.values[upper ? c.hi : c.lo];
    f.head = fmt::format(" {} {{its}} {} bound {}{}", upper ? "over" : "under", upper ? "upper" : "lower",
                         num(upper ? bound.hi() : bound.lo()), cu);
    f.detail = fmt::format(" by at least {}{}", format_lower(r.excess, 4), cu);
    f.excess = r.excess;
    // Where that excess is (the witness): the margin holds there, not over
    // the whole range below.
    const double t = r.witness->point[p.time_var].mid();
    if (b.lasts()) f.tail = " at " + share_of_block(b, {TimeRange{t, t}});
  } else {
    f.head = " violated";
  }
  if (!b.lasts()) f.tail += " at the block's instant";
  else if (!r.proven_violated.empty()) f.tail += "; violated at every instant of " + share_of_block(b, r.proven_violated);
  else f.tail += "; violated somewhere in " + share_of_block(b, r.violated);
  f.key = f.head + (f.detail.empty() ? f.tail : "");
  return f;
}

Finding undecided(const ConstraintReport& r, const Block& b) {
  Finding f;
  f.name = r.name;
  std::string where = "at the block's instant";
  if (b.lasts()) where = r.unknown.empty() ? "(the run stopped)" : "for " + share_of_block(b, r.unknown);
  f.head = " undecided " + where + (r.budget_exhausted ? " (box budget exhausted: raise --max-boxes)" : "");
  f.key = f.head;
  return f;
}

// One line per group, in the order the groups first appear.
std::vector<std::string> grouped(const std::string& label, const std::vector<Finding>& findings) {
  std::vector<std::string> keys;
  std::map<std::string, std::vector<const Finding*>> groups;
  for (const Finding& f : findings) {
    if (!groups.count(f.key)) keys.push_back(f.key);
    groups[f.key].push_back(&f);
  }
  std::vector<std::string> lines;
  for (const std::string& key : keys) {
    const std::vector<const Finding*>& g = groups[key];
    std::string names;
    for (const Finding* f : g) names += (names.empty() ? "" : ", ") + f->name;
    const Finding& lead = **std::max_element(g.begin(), g.end(), [](const Finding* a, const Finding* b) {
      return a->excess < b->excess;
    });
    std::string head = lead.head;
    if (const std::size_t at = head.find("{its}"); at != std::string::npos)
      head.replace(at, 5, g.size() > 1 ? "their" : "its");
    const std::string which = g.size() > 1 && !lead.detail.empty() ? " (" + lead.name + ")" : "";
    lines.push_back(label + ": " + names + head + lead.detail + which + lead.tail);
  }
  return lines;
}

// Time ranges of a block in the JSON, in program time; a block that lasts
// no time is verified over a placeholder range (block_duration): its ranges
// are its instant.
nlohmann::json block_ranges_json(const Block& b, const std::vector<TimeRange>& ranges) {
  if (!b.lasts() && !ranges.empty()) return ranges_json({TimeRange{b.t0, b.t0}});
  std::vector<TimeRange> program;
  for (const TimeRange& r : ranges) program.push_back(program_time(b, r));
  return ranges_json(program);
}

// The block's values in its shape's template: its numbers as exact doubles
// (degenerate domains), its duration's enclosure, T over [0, d]: a proof
// covers [0, d.hi], a witness lies in [0, d.lo], where every duration the
// enclosure allows still runs.
void set_block(ShapeModel& m, const Block& b) {
  const std::vector<double> values = gcode::block_parameters(b.piece);
  auto set = [](Variable& v, Interval outer, Interval inner) {
    v.outer = outer;
    v.inner = inner;
    v.lo_bound = v.hi_bound = Interval::empty();
  };
  for (std::size_t i = 0; i < values.size(); ++i) set(m.problem.vars[m.params[i]], values[i], values[i]);
  // A duration that is no double is one real in its enclosure: a witness
  // keeps the whole enclosure (an empty inner domain), so what it certifies
  // holds for the true duration.
  set(m.problem.vars[m.duration], b.d, b.d.is_degenerate() ? b.d : Interval::empty());
  set(m.problem.vars[m.problem.time_var], Interval(0.0, b.d.hi()), Interval(0.0, b.d.lo()));
}

// The text with runs of blanks made one, except inside comments.
std::string collapsed(const std::string& text) {
  std::string out;
  bool comment = false, blank = false;
  for (const char c : text) {
    const bool is_blank = c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
    if (!comment && is_blank) {
      blank = true;
      continue;
    }
    if (blank && !out.empty()) out += ' ';
    blank = false;
    if (c == '(') comment = true;
    if (c == ')') comment = false;
    out += c;
  }
  return out;
}

std::string where_written(const std::string& file, std::size_t line) {
  return file.empty() ? fmt::format("line {}", line)
                      : fmt::format("{}:{}", std::filesystem::path(file).filename().string(), line);
}

}  // namespace

const char* kind_name(gcode::Kind k) {
  switch (k) {
    case gcode::Kind::traverse: return "traverse";
    case gcode::Kind::feed_line: return "feed_line";
    case gcode::Kind::arc: return "arc";
    case gcode::Kind::dwell: return "dwell";
  }
  return "?";
}

std::string block_label(const Piece& p) {
  std::string s = where_written(p.file, p.line) + " (" + collapsed(p.source) + ")";
  if (!p.called_from.empty()) s += " called from " + where_written(p.called_from.back().file, p.called_from.back().line);
  return s;
}

BlockOutcome verify_block(ShapeModel& m, const Block& b, const VerifyOptions& options) {
  set_block(m, b);
  const Problem& p = m.problem;
  const VerifyReport report = verify(p, options);
  BlockOutcome out;
  out.verdict = report.verdict;
  out.interrupted = report.stopped && report.stop_reason == "interrupted" && report.verdict != Verdict::Violated;
  nlohmann::json cons = nlohmann::json::array();
  std::vector<Finding> findings;
  for (std::size_t i = 0; i < report.constraints.size(); ++i) {
    const ConstraintReport& r = report.constraints[i];
    const Constraint& c = p.constraints[i];
    nlohmann::json jc = {{"name", r.name}, {"verdict", verdict_name(r.verdict)}, {"range", range_json(r.range)},
                         {"unit", unit_json(c.unit)}};
    if (r.verdict == Verdict::Violated) {
      findings.push_back(violation(p, c, r, b));
      if (r.broken_bound) {
        jc["bound"] = r.broken_bound == Side::Upper ? "upper" : "lower";
        jc["excess"] = r.excess;
      }
      jc["violated"] = block_ranges_json(b, r.violated);
      jc["proven_violated"] = block_ranges_json(b, r.proven_violated);
    }
    if (!r.unknown.empty()) jc["unknown"] = block_ranges_json(b, r.unknown);
    if (r.verdict == Verdict::Unknown) findings.push_back(undecided(r, b));
    cons.push_back(std::move(jc));
  }
  const Piece& pc = b.piece;
  out.lines = grouped(block_label(pc), findings);
  out.json = {{"line", pc.line}, {"source", pc.source}, {"kind", kind_name(pc.kind)}, {"time", {b.t0, b.t1()}},
              {"verdict", verdict_name(report.verdict)}, {"constraints", std::move(cons)}};
  out.json["n"] = pc.n ? nlohmann::json(*pc.n) : nlohmann::json(nullptr);
  if (!pc.file.empty()) out.json["file"] = pc.file;
  if (!pc.called_from.empty()) {
    nlohmann::json calls = nlohmann::json::array();
    for (const gcode::CallSite& c : pc.called_from)
      calls.push_back({{"file", c.file.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.file)}, {"line", c.line}});
    out.json["called_from"] = std::move(calls);
  }
  if (pc.index_in_line > 1) out.json["index_in_line"] = pc.index_in_line;
  if (!b.lasts()) out.json["instant"] = true;
  if (!b.spec.empty()) out.json["spec"] = b.spec;
  return out;
}

}  // namespace ivm::cli

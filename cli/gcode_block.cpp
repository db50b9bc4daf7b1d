#include "cli/gcode_block.hpp"

#include "cli/finding_writer.hpp"
#include "cli/json.hpp"
#include "gcode/block_spec.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <map>

namespace ivm::cli {

namespace {

using gcode::Piece;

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

// Time ranges of a block in the JSON, in program time; a block that lasts
// no time is verified over a placeholder range (block_duration): its ranges
// are its instant.
nlohmann::json block_ranges_json(const Block& b, const std::vector<TimeRange>& ranges) {
  if (!b.lasts() && !ranges.empty()) return ranges_json({TimeRange{b.t0, b.t0}});
  std::vector<TimeRange> program;
  for (const TimeRange& r : ranges) program.push_back(program_time(b, r));
  return ranges_json(program);
}

// The block's clock: shares of the block in text, program time in JSON.
Clock block_clock(const Block& b) {
  return Clock{[&b](double t) { return share_of_block(b, {TimeRange{t, t}}); },
               [&b](const std::vector<TimeRange>& r) { return share_of_block(b, r); },
               [&b](const std::vector<TimeRange>& r) { return block_ranges_json(b, r); }};
}

// What the block's line says of one constraint that is not safe: grouped
// with the block's others that fail alike (same bound, or both undefined,
// or undecided over the same share), the group's line told once.
struct Told {
  const Finding* finding = nullptr;
  std::string key;     // what a group shares
  std::string head;    // after the names: " over its upper bound 0.95 m", " undefined", " undecided for ..."
  bool bound = false;  // the head is a broken bound's: "their" bound for a group
  std::string detail;  // " by at least 0.0215 m"
  std::string tail;    // " at 50% of the block; violated at every instant of ..."
  double excess = 0;   // the group is told by its largest
};

Told violation(const FindingText& text, const Finding& f, const Block& b) {
  Told t;
  t.finding = &f;
  if (f.witness && f.witness->undefined) {
    t.head = " undefined";
  } else if (f.broken && f.witness) {
    t.head = text.bound_broken(f, "its");
    t.bound = true;
    t.detail = text.excess(f);
    t.excess = f.excess;
    // Where that excess is (the witness): the margin holds there, not over
    // the whole range below.
    if (b.lasts()) t.tail = text.at_witness(f);
  } else {
    t.head = " violated";
  }
  if (!b.lasts()) t.tail += " at the block's instant";
  else if (!f.proven_violated.empty()) t.tail += "; " + text.everywhere(f);
  else t.tail += "; " + text.somewhere(f);
  // Constraints over one bound are one group whatever their excess and
  // instants (the lead's are told); the others only when told alike.
  t.key = t.head + (t.detail.empty() ? t.tail : "");
  return t;
}

Told undecided(const FindingText& text, const Finding& f, const Block& b) {
  Told t;
  t.finding = &f;
  std::string what = "undecided at the block's instant";
  if (b.lasts()) what = f.unknown.empty() ? "undecided (the run stopped)" : text.undecided(f);
  // The group's constraints may have had different budgets: no count.
  t.head = " " + what + text.budget_note(f, FindingText::Budget::Shared);
  t.key = t.head;
  return t;
}

// One line per group, in the order the groups first appear.
std::vector<std::string> grouped(const std::string& label, const FindingText& text, const std::vector<Told>& told) {
  std::vector<std::string> keys;
  std::map<std::string, std::vector<const Told*>> groups;
  for (const Told& t : told) {
    if (!groups.count(t.key)) keys.push_back(t.key);
    groups[t.key].push_back(&t);
  }
  std::vector<std::string> lines;
  for (const std::string& key : keys) {
    const std::vector<const Told*>& g = groups[key];
    std::string names;
    for (const Told* t : g) names += (names.empty() ? "" : ", ") + t->finding->name;
    const Told& lead = **std::max_element(g.begin(), g.end(), [](const Told* a, const Told* b) {
      return a->excess < b->excess;
    });
    const std::string head = lead.bound ? text.bound_broken(*lead.finding, g.size() > 1 ? "their" : "its") : lead.head;
    const std::string which = g.size() > 1 && !lead.detail.empty() ? " (" + lead.finding->name + ")" : "";
    lines.push_back(label + ": " + names + head + lead.detail + which + lead.tail);
  }
  return lines;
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
  bind_block(m, b.piece, b.d);
  const Problem& p = m.problem;
  const VerifyReport report = verify(p, options);
  BlockOutcome out;
  out.verdict = report.verdict;
  out.interrupted = report.stopped && report.stop_reason == "interrupted" && report.verdict != Verdict::Violated;
  const std::vector<Finding> findings = make_findings(p, report);
  const Clock clock = block_clock(b);
  const FindingText text(p, clock);
  nlohmann::json cons = nlohmann::json::array();
  std::vector<Told> told;
  for (const Finding& f : findings) {
    cons.push_back(finding_json(p, f, clock, JsonDetail::Brief));
    if (f.verdict == Verdict::Violated) told.push_back(violation(text, f, b));
    if (f.verdict == Verdict::Unknown) told.push_back(undecided(text, f, b));
  }
  const Piece& pc = b.piece;
  out.lines = grouped(block_label(pc), text, told);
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

// The JSON of a finding (cli/finding_writer.hpp); docs/cli.md lists its
// fields. nlohmann's objects keep their keys sorted: the order they are set
// in here is not the order they are written in.
#include "cli/finding_writer.hpp"

#include "cli/json.hpp"
#include "cli/units.hpp"

#include <cmath>

namespace ivm::cli {

namespace {

// Every variable's value at a witness point (the hidden derivatives left out).
nlohmann::json point_json(const Problem& p, const Box& w) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < p.vars.size(); ++i)
    if (!p.vars[i].hidden()) j[p.vars[i].name] = w[i].mid();
  return j;
}

void add_witness(nlohmann::json& j, const Problem& p, const Witness& w) {
  j["witness"] = point_json(p, w.point);
  j["witness_value"] = range_json(w.value);
  if (w.undefined) j["undefined"] = true;
  if (w.maybe_undefined) j["maybe_undefined"] = true;
  if (w.other) {
    j["witness_other"] = point_json(p, *w.other);
    j["witness_other_value"] = range_json(w.other_value);
  }
}

// The run's effort: boxes, the budget, and whether it ran out.
void add_effort(nlohmann::json& j, const Finding& f) {
  j["boxes"] = f.boxes;
  if (f.budget_exhausted) j["budget_exhausted"] = true;
  if (f.mapping_stopped) j["mapping_stopped"] = true;
  j["max_boxes"] = f.max_boxes;
}

}  // namespace

const char* side_name(Side side) noexcept { return side == Side::Upper ? "upper" : "lower"; }

nlohmann::json finding_json(const Problem& p, const Finding& f, const Clock& clock, JsonDetail detail) {
  const bool run = detail == JsonDetail::Run;
  nlohmann::json j = {{"name", f.name}, {"verdict", verdict_name(f.verdict)}, {"range", range_json(f.range)},
                      {"unit", unit_json(f.unit)}};
  if (run) {
    j["text"] = f.text;
    j["expression"] = f.expression;
    add_effort(j, f);
  }
  if (f.witness) {
    if (run) add_witness(j, p, *f.witness);
    if (f.broken) {
      j["bound"] = side_name(*f.broken);
      j["excess"] = f.excess;
    }
    j["violated"] = clock.ranges_json(f.violated);
    j["proven_violated"] = clock.ranges_json(f.proven_violated);
  }
  if (run && f.verdict == Verdict::Safe && !std::isnan(f.margin)) j["margin"] = f.margin;
  if (!f.unknown.empty()) j["unknown"] = clock.ranges_json(f.unknown);
  return j;
}

}  // namespace ivm::cli

// Core performance goals (issue 2):
//  - forward interval evaluation of the compiled 6-leg Gough model (legs and
//    inverse Jacobian, 39 uncertain ranges) costs at most 4x a double
//    evaluation of the same DAG (BM_ForwardInterval / BM_ForwardDouble);
//  - HC4 contraction by one leg-length constraint: >= 1e6 per second on one
//    core (BM_HC4LegLength, items_per_second).
// Also timed, without a goal: the forward and reverse interval gradients of
// one leg's cone (BM_ForwardGradientLeg, BM_ReverseGradientLeg).
#include "core/dag.hpp"
#include "parser/spec.hpp"

#include <benchmark/benchmark.h>

namespace {

const ivm::Problem& model() {
  static const ivm::Problem p = ivm::compile_spec_file(std::string(IVM_SOURCE_DIR) + "/bench/gough_forward.ivm");
  return p;
}

// A box of a realistic size for the branch and bound: a short time range and
// the full tolerance ranges.
ivm::Box bench_box(const ivm::Problem& p) {
  ivm::Box b = p.domain();
  b[p.time_var] = ivm::Interval(0.25, 0.25 + 1.0 / 64);
  return b;
}

void BM_ForwardInterval(benchmark::State& state) {
  const ivm::Problem& p = model();
  ivm::Workspace ws(p.dag);
  const ivm::Box box = bench_box(p);
  for (auto _ : state) {
    ivm::forward(p.dag, box, ws);
    benchmark::DoNotOptimize(ws.values.data());
  }
  state.counters["nodes"] = static_cast<double>(p.dag.size());
  state.counters["vars"] = static_cast<double>(p.dag.num_vars());
}
BENCHMARK(BM_ForwardInterval);

void BM_ForwardDouble(benchmark::State& state) {
  const ivm::Problem& p = model();
  ivm::Workspace ws(p.dag);
  const ivm::Box box = bench_box(p);
  std::vector<double> x(box.size());
  for (std::size_t i = 0; i < box.size(); ++i) x[i] = box[i].mid();
  for (auto _ : state) {
    ivm::forward_point(p.dag, x, ws);
    benchmark::DoNotOptimize(ws.point.data());
  }
  state.counters["nodes"] = static_cast<double>(p.dag.size());
}
BENCHMARK(BM_ForwardDouble);

void BM_HC4LegLength(benchmark::State& state) {
  const ivm::Problem& p = model();
  // Leg 1's stroke constraint and its cone.
  const ivm::Constraint* leg = nullptr;
  for (const auto& c : p.constraints)
    if (c.name == "leg1") leg = &c;
  if (!leg) {
    state.SkipWithError("no constraint leg1");
    return;
  }
  const std::vector<ivm::NodeId> cone = ivm::cone(p.dag, std::span<const ivm::NodeId>(&leg->expr, 1));
  ivm::Workspace ws(p.dag);
  const ivm::Box box0 = bench_box(p);
  // The negated upper stroke: rho1 >= 0.74, which cuts into the box.
  const ivm::Interval target(0.74, ivm::Interval::inf());
  ivm::Box box;
  for (auto _ : state) {
    box = box0;
    benchmark::DoNotOptimize(ivm::contract(p.dag, leg->expr, target, box, ws, cone));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["cone"] = static_cast<double>(cone.size());
}
BENCHMARK(BM_HC4LegLength);

// The gradient passes the mean-value and monotonicity steps use: leg 1's
// cone, differentiated with respect to every variable it depends on.
struct LegCone {
  std::vector<ivm::NodeId> cone;
  std::vector<std::uint32_t> vars;
  ivm::NodeId root = ivm::kNoNode;
};
LegCone leg_cone(const ivm::Problem& p) {
  LegCone l;
  for (const auto& c : p.constraints)
    if (c.name == "leg1") l.root = c.expr;
  if (l.root == ivm::kNoNode) return l;
  l.cone = ivm::cone(p.dag, std::span<const ivm::NodeId>(&l.root, 1));
  for (std::uint32_t j = 0; j < p.dag.num_vars(); ++j)
    if (p.dag.depends_on(l.root, j)) l.vars.push_back(j);
  return l;
}

void BM_ForwardGradientLeg(benchmark::State& state) {
  const ivm::Problem& p = model();
  const LegCone l = leg_cone(p);
  if (l.root == ivm::kNoNode) {
    state.SkipWithError("no constraint leg1");
    return;
  }
  ivm::Workspace ws(p.dag);
  const ivm::Box box = bench_box(p);
  for (auto _ : state) {
    ivm::forward_gradient(p.dag, box, ws, l.cone, l.vars);
    benchmark::DoNotOptimize(ws.grad.data());
  }
  state.counters["cone"] = static_cast<double>(l.cone.size());
  state.counters["vars"] = static_cast<double>(l.vars.size());
}
BENCHMARK(BM_ForwardGradientLeg);

void BM_ReverseGradientLeg(benchmark::State& state) {
  const ivm::Problem& p = model();
  const LegCone l = leg_cone(p);
  if (l.root == ivm::kNoNode) {
    state.SkipWithError("no constraint leg1");
    return;
  }
  ivm::Workspace ws(p.dag);
  const ivm::Box box = bench_box(p);
  std::vector<ivm::Interval> g;
  for (auto _ : state) {
    ivm::reverse_gradient(p.dag, box, ws, l.cone, l.root, l.vars, g);
    benchmark::DoNotOptimize(g.data());
  }
  state.counters["cone"] = static_cast<double>(l.cone.size());
  state.counters["vars"] = static_cast<double>(l.vars.size());
}
BENCHMARK(BM_ReverseGradientLeg);

}  // namespace

BENCHMARK_MAIN();

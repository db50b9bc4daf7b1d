// The point refiner: NLopt's COBYLA (derivative-free, bounded). It only
// proposes points; nothing it returns counts until the witness finder has
// certified it by interval evaluation.
//
// NLopt is loaded on first use (dlopen), not linked: Debian's libnlopt is
// built with BIND_NOW, so merely linking it costs every run the resolution of
// its 225 symbols, about 0.3 ms, more than the whole solving time of an easy
// question; most runs never refine a point.
#pragma once

#include <functional>
#include <vector>

namespace ivm::steps {

// Maximises f over the box [lb, ub] from z with COBYLA, initial steps
// `step`, at most `evaluations` evaluations (a count, never a time: results
// must not depend on the machine load); z ends at the best point found.
// NLopt's failures (round-off, bad steps) leave z at its best point so far.
// Throws std::runtime_error when NLopt cannot be loaded.
void maximise_cobyla(const std::function<double(const double*)>& f, const std::vector<double>& lb,
                     const std::vector<double>& ub, const std::vector<double>& step, int evaluations,
                     std::vector<double>& z);

}  // namespace ivm::steps

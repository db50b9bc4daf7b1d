// `verify --law`: a question whose free variables follow time laws, verified
// segment by segment (core/law.hpp) and reported as one run.
#pragma once

#include "core/law.hpp"
#include "verifier/verifier.hpp"

#include <vector>

namespace ivm {

// Verifies `problem` with each variable of `laws` following its law. The
// options hold for the whole run: the time limit and --first end it (the
// segments not run are reported unknown over their time ranges), the
// progress spans all segments. A witness gives each law variable its law's
// value at the witness instant; its constraint's `vars` list them.
VerifyReport verify_law(const Problem& problem, const BoundLaw& law, const VerifyOptions& options);

}  // namespace ivm

// Phase 4 of optimize: certifying the law the machine runs. The planned rows
// become decimals (times: the shortest decimal that reads back as the
// step's end; values: 12 digits) and the law those decimals spell is the one
// certified: each segment of the interpolated law is verified (the free
// variables replaced by their linear laws, over every uncertain value), and
// its objective bounded; a segment that is not proven safe bans its edge and
// the path is planned again (optimizer/planner.hpp). Once every segment is
// proven, the segments that may hold the law's peak are bounded to alpha / 2
// (refine_peak). Unit tests: tests/optimizer/test_certify.cpp.
#pragma once

#include "core/law.hpp"
#include "optimizer/free_boxes.hpp"
#include "optimizer/objective.hpp"
#include "optimizer/optimizer.hpp"
#include "optimizer/run.hpp"

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace ivm::opt {

// The row times as decimals: the spec's exact ends where known, so that the
// table covers the time range; interior rows the shortest decimal that reads
// back as the step's end (0.24, not 0.23999999999999999: the law is the
// one the decimals spell, whatever they are).
std::vector<Decimal> time_rows(const Problem& p, const std::vector<StepResult>& steps);

// A row value as the table prints it: 12 digits (the law certified is the
// one these texts describe), unless they read back outside the variable's
// domain (a value at its end, -pi say, rounded outwards): then the shortest
// text that reads back as the value itself.
std::string value_text(double x, const Interval& domain);

// The law the table will spell, bound to the free variables: a row per
// entry of `times`, its values value_text of `rows` (the outer domains), or
// the texts of a pinned first (`start`) or last (`end`) row where given.
// Throws std::logic_error when two rows' times are closer than a rounding.
BoundLaw spelled_law(const Problem& p, const std::vector<std::size_t>& free_vars, const std::vector<Decimal>& times,
                     const std::vector<FreeValues>& rows, const std::vector<std::string>& start,
                     const std::vector<std::string>& end);

// The certified maximum of the objective along the segments of a law, with
// what it learnt per segment: the largest certified lower bound found (the
// law reaches it there) and where (the instant and uncertain values of that
// value, a point of the problem's variables). Each segment's slots are its
// own: segments may be bounded on different threads.
class LawMaxima {
 public:
  LawMaxima(const Problem& p, const BoundLaw& law);
  // The maximum on segment k to `tolerance`, within `max_boxes`.
  Maximum operator()(std::size_t k, double tolerance, std::size_t max_boxes);
  const std::vector<double>& peak_lower() const { return peak_lower_; }
  const std::vector<Box>& peak_at() const { return peak_at_; }

 private:
  const Problem& p_;
  const BoundLaw& law_;
  std::vector<double> peak_lower_;
  std::vector<Box> peak_at_;
};

// The peak of the objective along pieces (the law's segments, or the steps
// at a fixed value) to alpha: every piece whose coarse bound `uppers[k]`
// lies above what is proven to be reached (the largest of `lowers`) plus
// alpha / 2 is bounded again to alpha / 2 (`piece(k, tolerance,
// max_boxes)`), on the threads; each refined piece counts as a task done
// when `progress` is set. alpha is `alpha_option` when > 0, else 1e-3 of the
// peak reached.
struct RefinedPeak {
  double alpha = 0;
  std::vector<double> uppers;
  std::size_t boxes = 0;
};
using PieceMaximum = std::function<Maximum(std::size_t, double, std::size_t)>;
RefinedPeak refine_peak(const Run& run, double alpha_option, const std::vector<double>& lowers,
                        std::vector<double> uppers, const PieceMaximum& piece, bool progress);

// Each segment of `law` verified (one thread per segment) and, where proven
// safe, its objective bounded coarsely (to kCoarseShare of |estimate_peak|,
// within kCoarseBoxes) by `maxima`. Each segment counts as a task done.
struct SegmentChecks {
  std::vector<char> proven;    // per segment
  std::vector<double> upper;   // per segment: the coarse bound where proven, else +inf
  std::size_t boxes = 0;
};
SegmentChecks check_segments(const Run& run, const BoundLaw& law, double estimate_peak, LawMaxima& maxima);

struct CertifyOptions {
  double max_rate = 0;
  double alpha = 0;                      // --alpha; 0: 1e-3 of the law's peak
  std::vector<std::string> start, end;   // pinned rows' texts, or empty
  bool refine = true;                    // move the planned rows (refine_rows); false: the candidates as given
};

// The phase: plan (planner.hpp), refine, spell, check; ban the segments not
// proven and plan again, at most 16 times. Goes on with a law proven safe on
// every segment, its bounds per step (`upper`, to alpha where the peak may
// be), the lower bounds and points of its segment maxima, and alpha.
// Undecided when no path is left or no planned law could be certified;
// interrupted when the interrupt is seen after a verification or at the end.
// `upper` is kept across attempts (a segment not proven keeps the bound of
// an earlier attempt), as the undecided report shows it.
struct CertifiedLaw {
  PhaseEnd end;
  BoundLaw law;
  std::vector<double> upper;       // per step
  std::vector<double> peak_lower;  // per step
  std::vector<Box> peak_at;        // per step
  double alpha = 0;
  std::size_t boxes = 0;
  std::size_t replans = 0;
};
CertifiedLaw certify_law(const Run& run, const std::vector<StepResult>& steps,
                         const std::vector<std::vector<FreeValues>>& cand, const CertifyOptions& options);

}  // namespace ivm::opt

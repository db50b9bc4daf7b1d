#include "cli/gcode_stretches.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>

namespace ivm::cli {

namespace {

using Outcome = opt::OptimizeReport::Outcome;
constexpr std::size_t kNone = SpinLaw::kNone;

// A thread's copy of the templates (a block is bound into its shape's before
// each optimisation) and the threads each of its optimisations has.
struct Worker {
  std::size_t id = 0;
  std::array<ShapeModel, gcode::kShapes> models;
  unsigned threads = 1;
};

struct Stretch {
  std::size_t first = 0, last = 0;  // its blocks [first, last)
  // Its head's optimisation with a free start (stretches after the first):
  // Pending until a thread has done it or skipped it.
  enum class Head { Pending, Solved, Failed, Skipped };
  Head head = Head::Pending;
  std::string start;  // Solved: where the head's law starts, the value at the boundary
  opt::OptimizeReport head_law;  // Solved: the head's law (a step back may replace it in the block)
  // NotRun: not yet, or cut short (a block before it has no law);
  // JoinFailed: its last block has no law ending at the next head's start.
  enum class State { NotRun, Done, JoinFailed, Failed };
  State state = State::NotRun;
  std::size_t failed = kNone;  // Failed: the block left without a law
};

std::vector<Stretch> cut(const std::vector<SpinBlock>& blocks) {
  std::vector<Stretch> out;
  auto close = [&](std::size_t first, std::size_t last) {
    Stretch s;
    s.first = first;
    s.last = last;
    out.push_back(std::move(s));
  };
  std::size_t first = 0, steps = 0;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    steps += blocks[i].steps;
    if (steps >= kStretchSteps && i + 1 - first >= 2 && i + 1 < blocks.size()) {
      close(first, i + 1);
      first = i + 1;
      steps = 0;
    }
  }
  if (first < blocks.size()) close(first, blocks.size());
  return out;
}

// The share of the program's steps done: the blocks solved, and the share of
// each thread's optimisation in flight (the admissible sets are most of the
// work; the law's certification and bounds the rest). Thread-safe.
class StepProgress {
 public:
  StepProgress(std::function<void(double)> report, const std::vector<SpinBlock>& blocks, std::size_t workers)
      : report_(std::move(report)), counted_(blocks.size(), false), in_flight_(workers, 0) {
    for (const SpinBlock& b : blocks) total_ += static_cast<double>(b.steps);
  }
  void at(std::size_t worker, double steps, const char* phase, double f) {
    const std::lock_guard<std::mutex> lock(mutex_);
    in_flight_[worker] = steps * (std::string_view(phase) == "admissible sets" ? 0.7 * f : 0.7 + 0.3 * f);
    show();
  }
  // Block i optimised (a block optimised again counts once).
  void done(std::size_t worker, std::size_t i, double steps) {
    const std::lock_guard<std::mutex> lock(mutex_);
    in_flight_[worker] = 0;
    if (!counted_[i]) done_ += steps;
    counted_[i] = true;
    show();
  }

 private:
  void show() {
    if (!report_) return;
    double s = done_;
    for (const double x : in_flight_) s += x;
    report_(std::min(1.0, s / std::max(1.0, total_)));
  }
  std::function<void(double)> report_;
  std::mutex mutex_;
  std::vector<bool> counted_;
  std::vector<double> in_flight_;
  double done_ = 0, total_ = 0;
};

const std::string& first_value(const opt::OptimizeReport& r) { return r.law.values.front()[0].text; }

class Solver {
 public:
  Solver(std::vector<SpinBlock>& blocks, const SpinLawOptions& options, std::size_t workers)
      : blocks_(blocks), options_(options), stretches_(cut(blocks)), progress_(options.progress, blocks, workers) {}

  std::size_t stretches() const { return stretches_.size(); }

  // Every head first, then every stretch, handed out in that order to the
  // workers: a stretch waits only for heads, which wait for nothing and were
  // handed out before it.
  void run_parallel(std::vector<Worker>& workers) {
    const std::size_t heads = stretches_.size() - 1, tasks = heads + stretches_.size();
    std::atomic<std::size_t> next{0};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    auto work = [&](Worker& w) {
      for (std::size_t t; (t = next.fetch_add(1)) < tasks;) {
        try {
          if (t < heads) head_task(t + 1, w);
          else if (stretches_[t - heads].first <= stop_.load()) run_stretch(t - heads, w, true);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(failure_mutex);
          if (!failure) failure = std::current_exception();
          stop_.store(0);  // the other tasks skip their work
          if (t < heads) set_head(t + 1, Stretch::Head::Skipped);
        }
      }
    };
    std::vector<std::thread> threads;
    for (std::size_t i = 1; i < workers.size(); ++i) threads.emplace_back(work, std::ref(workers[i]));
    work(workers[0]);
    for (std::thread& t : threads) t.join();
    if (failure) std::rethrow_exception(failure);
  }

  // In program order: the stretches not run are run, a join that failed is
  // given up (the two stretches become one), up to the first block without
  // a law. Only the program and the options decide what this returns.
  SpinLaw resolve(Worker& w) {
    for (std::size_t k = 0; k < stretches_.size();) {
      Stretch& s = stretches_[k];
      if (s.state == Stretch::State::NotRun) run_stretch(k, w, false);
      if (s.state == Stretch::State::JoinFailed) {
        give_up_join(k, w);
        continue;
      }
      for (std::size_t i = s.first; i < s.last; ++i) blocks_[i].stretch = k;
      if (s.state == Stretch::State::Failed) return {s.failed, stretches_.size()};
      ++k;
    }
    return {kNone, stretches_.size()};
  }

 private:
  enum class End { Done, Failed, Stopped };
  struct ChainEnd {
    End end = End::Done;
    std::size_t at = kNone;  // Failed: the block left without a law
  };

  // One optimisation of block i on the worker's template of its shape, its
  // law's ends pinned or free.
  opt::OptimizeReport optimize(std::size_t i, const std::optional<std::string>& start,
                               const std::optional<std::string>& end, Worker& w) {
    const SpinBlock& b = blocks_[i];
    ShapeModel& m = w.models[static_cast<std::size_t>(gcode::shape_of(*b.piece))];
    bind_block(m, *b.piece, b.d);
    opt::OptimizeOptions o = options_.base;
    const Interval time = m.problem.vars[m.problem.time_var].outer;
    o.dt = (time.hi() - time.lo()) / static_cast<double>(b.steps);
    o.threads = w.threads;
    if (start) o.start = {*start};
    if (end) o.end = {*end};
    const double steps = static_cast<double>(b.steps);
    o.progress = [this, &w, steps](const char* phase, double f) { progress_.at(w.id, steps, phase, f); };
    opt::OptimizeReport r = opt::optimize(folded_block(m), o);
    progress_.done(w.id, i, steps);
    return r;
  }

  // Chains blocks [a, b), each pinned at its start where the previous law
  // ends (the program's first block at 0, where the machine is: the
  // program's own orientation), the last one's end pinned to `end` when
  // given. `may_stop`: cut short past a block known to have no law.
  ChainEnd chain(std::size_t a, std::size_t b, const std::optional<std::string>& end, Worker& w, bool may_stop) {
    for (std::size_t i = a; i < b; ++i) {
      if (may_stop && i > stop_.load()) return {End::Stopped};
      SpinBlock& blk = blocks_[i];
      const std::optional<std::string> pin = i + 1 == b ? end : std::nullopt;
      blk.start = i == 0 ? std::string("0") : blocks_[i - 1].end();
      blk.report = optimize(i, blk.start, pin, w);
      if (!blk.solved() && i > 0) {
        // The previous law ends where this block cannot start. One step back:
        // this block's law with a free start, then the previous block's law
        // again (from its own start), its end pinned to that start.
        opt::OptimizeReport free = optimize(i, std::nullopt, pin, w);
        if (free.outcome == Outcome::Law) {
          SpinBlock& prev = blocks_[i - 1];
          opt::OptimizeReport back = optimize(i - 1, prev.start, first_value(free), w);
          if (back.outcome == Outcome::Law) {
            prev.report = std::move(back);
            blk.start = first_value(free);
            blk.report = std::move(free);
          }
        } else {
          blk.report = std::move(free);  // no law at all, whatever the start
        }
      }
      if (!blk.solved()) return {End::Failed, i};
    }
    return {};
  }

  void set_head(std::size_t k, Stretch::Head h) {
    {
      const std::lock_guard<std::mutex> lock(head_mutex_);
      stretches_[k].head = h;
    }
    head_done_.notify_all();
  }
  Stretch::Head wait_head(std::size_t k) {
    std::unique_lock<std::mutex> lock(head_mutex_);
    head_done_.wait(lock, [&] { return stretches_[k].head != Stretch::Head::Pending; });
    return stretches_[k].head;
  }

  // Stretch k's head with a free start: where its law starts is where the
  // previous stretch must end.
  Stretch::Head solve_head(std::size_t k, Worker& w) {
    const std::size_t i = stretches_[k].first;
    SpinBlock& blk = blocks_[i];
    blk.report = optimize(i, std::nullopt, std::nullopt, w);
    if (!blk.solved()) {
      lower_stop(i);  // no law at all, whatever the start
      return Stretch::Head::Failed;
    }
    blk.start = first_value(blk.report);
    stretches_[k].start = blk.start;
    stretches_[k].head_law = blk.report;
    return Stretch::Head::Solved;
  }
  void head_task(std::size_t k, Worker& w) {
    set_head(k, stretches_[k].first > stop_.load() ? Stretch::Head::Skipped : solve_head(k, w));
  }
  // After the parallel phase: the head, solved now if it was skipped.
  Stretch::Head ensure_head(std::size_t k, Worker& w) {
    if (stretches_[k].head == Stretch::Head::Pending || stretches_[k].head == Stretch::Head::Skipped)
      stretches_[k].head = solve_head(k, w);
    return stretches_[k].head;
  }

  // Stretch k: its head (after the first stretch), then its other blocks
  // chained up to the last one, pinned to end where the next head starts.
  void run_stretch(std::size_t k, Worker& w, bool parallel) {
    Stretch& s = stretches_[k];
    std::size_t from = s.first;
    if (k > 0) {
      const Stretch::Head h = parallel ? wait_head(k) : ensure_head(k, w);
      if (h == Stretch::Head::Skipped) return;  // NotRun
      if (h == Stretch::Head::Failed) {
        s.state = Stretch::State::Failed;
        s.failed = s.first;
        return;
      }
      // A run cut short may have stepped back into the head: run again, the
      // stretch starts from the head's own law, as when it was not cut.
      blocks_[s.first].start = s.start;
      blocks_[s.first].report = s.head_law;
      from = s.first + 1;
    }
    chain_to_end(k, from, w, parallel);
  }

  // Chains stretch k's blocks [from, last), the last one pinned to end where
  // the next stretch's head starts: none after the last stretch, nor when
  // that head has no law (the run stops there anyway).
  void chain_to_end(std::size_t k, std::size_t from, Worker& w, bool parallel) {
    Stretch& s = stretches_[k];
    const bool last_stretch = k + 1 == stretches_.size();
    ChainEnd e = chain(from, last_stretch ? s.last : s.last - 1, std::nullopt, w, parallel);
    std::optional<std::string> pin;
    if (e.end == End::Done && !last_stretch) {
      const Stretch::Head h = parallel ? wait_head(k + 1) : ensure_head(k + 1, w);
      if (h == Stretch::Head::Skipped) return;  // NotRun
      if (h == Stretch::Head::Solved) pin = stretches_[k + 1].start;
      e = chain(std::max(from, s.last - 1), s.last, pin, w, parallel);
    }
    if (e.end == End::Stopped) return;  // NotRun
    if (e.end == End::Done) {
      s.state = Stretch::State::Done;
    } else if (pin && e.at + 1 == s.last) {
      s.state = Stretch::State::JoinFailed;
    } else {
      s.state = Stretch::State::Failed;
      s.failed = e.at;
      lower_stop(e.at);
    }
  }

  // Stretch k's last block has no law ending where stretch k + 1 starts: the
  // two become one stretch, chained again from that last block on (the next
  // head then pinned at its start where the law reaches it).
  void give_up_join(std::size_t k, Worker& w) {
    Stretch& s = stretches_[k];
    const std::size_t from = s.last - 1;
    s.last = stretches_[k + 1].last;
    stretches_.erase(stretches_.begin() + static_cast<std::ptrdiff_t>(k) + 1);
    chain_to_end(k, from, w, false);
  }

  void lower_stop(std::size_t i) {
    std::size_t s = stop_.load();
    while (i < s && !stop_.compare_exchange_weak(s, i)) {
    }
  }

  std::vector<SpinBlock>& blocks_;
  const SpinLawOptions& options_;
  std::vector<Stretch> stretches_;
  StepProgress progress_;
  // The first block known to have no law: the work past it is skipped in
  // the parallel phase (and done in program order after it, if a join given
  // up changes what comes before).
  std::atomic<std::size_t> stop_{kNone};
  std::mutex head_mutex_;
  std::condition_variable head_done_;
};

}  // namespace

SpinLaw solve_spin_law(std::vector<SpinBlock>& blocks, const std::array<ShapeModel, gcode::kShapes>& shapes,
                       const SpinLawOptions& options) {
  if (blocks.empty()) return {};
  const unsigned threads = std::max(1u, options.threads);
  Solver solver(blocks, options, threads);
  // One worker per stretch at most; the threads left over work inside each
  // optimisation (the optimiser's law is the same for any thread count).
  const std::size_t n = std::min<std::size_t>(threads, solver.stretches());
  std::vector<Worker> workers(n);
  for (std::size_t i = 0; i < n; ++i) workers[i] = {i, shapes, std::max(1u, threads / static_cast<unsigned>(n))};
  solver.run_parallel(workers);
  workers[0].threads = threads;
  return solver.resolve(workers[0]);
}

}  // namespace ivm::cli

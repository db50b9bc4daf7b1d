#include "verifier/refiner.hpp"

#include <nlopt.h>

#include <dlfcn.h>

#include <mutex>
#include <stdexcept>
#include <string>

namespace ivm::steps {

namespace {

// NLopt's soname: the ABI the headers describe.
constexpr const char* kNloptLibrary = "libnlopt.so.0";

// The C API functions the refiner uses, resolved from the loaded library.
struct Nlopt {
  decltype(&nlopt_create) create = nullptr;
  decltype(&nlopt_destroy) destroy = nullptr;
  decltype(&nlopt_set_lower_bounds) set_lower_bounds = nullptr;
  decltype(&nlopt_set_upper_bounds) set_upper_bounds = nullptr;
  decltype(&nlopt_set_initial_step) set_initial_step = nullptr;
  decltype(&nlopt_set_maxeval) set_maxeval = nullptr;
  decltype(&nlopt_set_xtol_rel) set_xtol_rel = nullptr;
  decltype(&nlopt_set_max_objective) set_max_objective = nullptr;
  decltype(&nlopt_optimize) optimize = nullptr;
  std::string error;  // why it could not be loaded
};

template <class F>
bool resolve(void* lib, const char* name, F& out) {
  out = reinterpret_cast<F>(dlsym(lib, name));
  return out != nullptr;
}

const Nlopt& nlopt() {
  static Nlopt api;
  static std::once_flag once;
  std::call_once(once, [] {
    void* lib = dlopen(kNloptLibrary, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
      const char* why = dlerror();
      api.error = std::string("cannot load ") + kNloptLibrary + ": " + (why ? why : "unknown error");
      return;
    }
    const bool ok = resolve(lib, "nlopt_create", api.create) && resolve(lib, "nlopt_destroy", api.destroy) &&
                    resolve(lib, "nlopt_set_lower_bounds", api.set_lower_bounds) &&
                    resolve(lib, "nlopt_set_upper_bounds", api.set_upper_bounds) &&
                    resolve(lib, "nlopt_set_initial_step", api.set_initial_step) &&
                    resolve(lib, "nlopt_set_maxeval", api.set_maxeval) &&
                    resolve(lib, "nlopt_set_xtol_rel", api.set_xtol_rel) &&
                    resolve(lib, "nlopt_set_max_objective", api.set_max_objective) &&
                    resolve(lib, "nlopt_optimize", api.optimize);
    if (!ok) api.error = std::string(kNloptLibrary) + " lacks a function of the NLopt C API";
  });
  if (!api.error.empty()) throw std::runtime_error(api.error);
  return api;
}

double call_objective(unsigned, const double* x, double*, void* data) {
  return (*static_cast<const std::function<double(const double*)>*>(data))(x);
}

// Destroys the optimiser however the scope ends.
struct Optimiser {
  const Nlopt& api;
  nlopt_opt opt;
  ~Optimiser() {
    if (opt) api.destroy(opt);
  }
};

}  // namespace

void maximise_cobyla(const std::function<double(const double*)>& f, const std::vector<double>& lb,
                     const std::vector<double>& ub, const std::vector<double>& step, int evaluations,
                     std::vector<double>& z) {
  const Nlopt& api = nlopt();
  Optimiser o{api, api.create(NLOPT_LN_COBYLA, static_cast<unsigned>(z.size()))};
  if (!o.opt) return;
  api.set_lower_bounds(o.opt, lb.data());
  api.set_upper_bounds(o.opt, ub.data());
  api.set_initial_step(o.opt, step.data());
  api.set_maxeval(o.opt, evaluations);
  api.set_xtol_rel(o.opt, 1e-15);
  api.set_max_objective(o.opt, call_objective, const_cast<std::function<double(const double*)>*>(&f));
  double best = 0;
  api.optimize(o.opt, z.data(), &best);  // z is updated in place whatever the result code
}

}  // namespace ivm::steps

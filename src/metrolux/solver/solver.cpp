// Metropolis iteration and plain stochastic ray shooting (paper §2, ALGORITHM.md §3-5).
//
// A NOTE ON THE NORMALISATION b. The paper sets b = Lum(Σ Ld), but every Metropolis step
// deposits main-part luminance (1-a) b + a b = b, so that sum only reproduces the b it started
// from (ALGORITHM.md §4). b = ∫ I(u) du instead comes from the large steps: they are uniform
// samples of U, so the mean of I over all of them is an unbiased estimate of b for the radiance
// they were shot with (Kelemen et al. 2002). I varies over orders of magnitude (it grows like
// 1/A_i on small patches), so one iteration's mean is noisy (±10% at 10^4 samples on `room`),
// and a per-iteration b would feed that noise back into the radiance the next iteration shoots
// with. So chains deposit unit-luminance samples F/I, and Ld = b̄ * (Σ unit deposits) / steps
// with b̄ the mean of I over all large steps since the burn-in. The radiance those large steps
// were shot with converges (it is the running average), so b̄ converges to b of the fixed point:
// the estimate is consistent, and the furnace and power-balance tests check it.
//
// ITERATIONS. Within an iteration of K steps the radiance, the CDF and the mapping u -> (y, x)
// are frozen, so the current state's I(u) is cached; chains carry their state over to the next
// iteration's CDF (BasicMethod::carry_over). Burn-in iterations (start-up, ALGORITHM.md §5) use
// plain shooting, which needs no b, and shoot with the previous iteration's estimate alone
// (Jacobi: the mean converges like rho^k); their averages are discarded. After them Ld is the
// running average over all later steps (paper §2.3), which is what the next iteration shoots
// with. Both methods share the burn-in, so comparisons at equal rays stay fair.
//
// DETERMINISM. Chain k uses Rng(seed, k) and a fixed share of the iteration's steps; deposits
// are recorded per chain and folded in chain order by one thread, with the representative
// replacements drawn from an RNG seeded by (seed, iteration). The result depends on the seed
// and the chain count only, not on the thread count or scheduling.
#include "metrolux/solver/solver.h"

#include "metrolux/solver/basic_method.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"
#include "metrolux/util/rng.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <memory>
#include <cmath>
#include <thread>

namespace metrolux {

SolverMethod parse_solver_method(const std::string& name) {
  if (name == "metropolis") return SolverMethod::metropolis;
  if (name == "shooting") return SolverMethod::shooting;
  fail("unknown solver method '{}' (expected metropolis or shooting)", name);
}

const char* to_string(SolverMethod m) { return m == SolverMethod::metropolis ? "metropolis" : "shooting"; }

namespace {

// One weighted deposit on a receiving side, already divided by the sampling density of its
// method (I(u) for Metropolis; 1 for shooting). Main parts are E ⊙ rho(wi)/pi.
struct Deposit {
  uint32_t side;
  bool glossy;
  bool scaled;              // true: per unit b (multiplied by b̄ when folded); false: absolute
  Rgb main, main_ind;       // w * E ⊙ rho / pi (per unit b)
  float dlum, dlum_ind;     // w * |Lum(E ⊙ Δa)| (per unit b)
  Rgb E, E_ind;             // only if glossy: the irradiance sample (any scale)
  Vec3 wi;
};

struct Chain {
  Rng rng;
  UnitPoint u{};
  Transfer current;
  bool has_state = false;
  std::vector<Deposit> deposits;
  double b_sum = 0;
  long long b_count = 0, steps = 0, rays = 0, accepted = 0, proposed = 0, large = 0;
  void reset_counters() { b_sum = 0; b_count = 0; steps = rays = accepted = proposed = large = 0; deposits.clear(); }
};

UnitPoint uniform_point(Rng& rng) {
  return {rng.uniform_double(), rng.uniform_double(), rng.uniform_double(), rng.uniform_double()};
}

// Uniform perturbation in a box of edge `size` around u, wrapped around the unit cube (§2.5).
UnitPoint perturb(const UnitPoint& u, double size, Rng& rng) {
  UnitPoint v;
  for (int i = 0; i < 4; ++i) {
    double x = u[i] + (rng.uniform_double() - 0.5) * size;
    x -= std::floor(x);
    v[i] = x < 1.0 ? x : 0.0;
  }
  return v;
}

void record(const World& world, Chain& chain, const Transfer& t, double weight, bool scaled) {
  if (!(weight > 0)) return;
  const uint32_t mat = world.material_id(RadianceState::patch_of(t.side));
  const Brdfs& brdfs = world.brdfs();
  const Rgb rho = brdfs.rho(mat, t.cos_x);
  const auto w = static_cast<float>(weight);
  Deposit d{};
  d.side = t.side;
  d.scaled = scaled;
  d.main = t.E * rho * (w * kInvPi);
  d.main_ind = t.E_ind * rho * (w * kInvPi);
  d.glossy = brdfs.material(mat).is_glossy();
  if (d.glossy) {
    const Rgb da = brdfs.delta_a(mat, t.cos_x);
    d.dlum = w * std::abs(luminance(t.E * da));
    d.dlum_ind = w * std::abs(luminance(t.E_ind * da));
    d.E = t.E;
    d.E_ind = t.E_ind;
    d.wi = t.wi_world;
  }
  chain.deposits.push_back(d);
}

// Start-up (ALGORITHM.md §5): the chain's first state is drawn by importance resampling —
// among `candidates` uniform samples of U, one is chosen with probability proportional to I —
// so that it is already close to the stationary density I/b; a chain started at a plain uniform
// sample over-weights low-importance (large, dim) patches until it has mixed, and through the
// iteration that bias feeds back into the power. All candidates are uniform samples of U and
// count towards b. Gives up after max_tries draws without a valid one.
bool initialise(const BasicMethod& basic, Chain& c, int candidates, int max_tries) {
  double weight_sum = 0;
  int valid = 0;
  for (int i = 0; i < max_tries && valid < candidates; ++i) {
    UnitPoint u = uniform_point(c.rng);
    Transfer t = basic.map(u);
    ++c.rays;
    ++c.b_count;
    if (!t.valid) continue;
    ++valid;
    c.b_sum += t.importance;
    weight_sum += t.importance;
    if (c.rng.uniform_double() * weight_sum < t.importance) {  // weighted reservoir of size 1
      c.u = u;
      c.current = t;
    }
  }
  c.has_state = valid > 0;
  return c.has_state;
}

void run_metropolis_chain(const World& world, const BasicMethod& basic, const BasicMethod* previous,
                          const SolverOptions& o, double b_tilde, Chain& c, long long steps,
                          const std::atomic<bool>* cancel) {
  if (c.has_state) {  // the radiance changed: carry the state over and re-evaluate it (one ray)
    if (previous) c.u = basic.carry_over(c.u, *previous);
    c.current = basic.map(c.u);
    ++c.rays;
    c.has_state = c.current.valid;
  }
  if (!c.has_state && !initialise(basic, c, 1024, 100000)) return;
  for (long long k = 0; k < steps; ++k) {
    if ((k & 255) == 0 && cancel && cancel->load(std::memory_order_relaxed)) break;
    const bool large = c.rng.uniform() < o.large_step_probability;
    UnitPoint ut = large ? uniform_point(c.rng) : perturb(c.u, o.small_step_size, c.rng);
    Transfer tt = basic.map(ut);
    ++c.rays;
    ++c.steps;
    ++c.proposed;
    if (large) {
      ++c.large;
      ++c.b_count;
      if (tt.valid) c.b_sum += tt.importance;
    }
    const double I = c.current.importance;
    const double It = tt.valid ? tt.importance : 0.0;
    const double a = std::min(1.0, It / I);
    // Rejected samples reused: (1-a) on the current state, a on the tentative one (§1.1), each
    // divided by its density. With large-step MIS (Kelemen et al. 2002, §4) the density is the
    // balance-heuristic mixture of the chain's I/b and the large steps' uniform p_large: the
    // chain's part b F / (I + p_large b̃) is per unit b, the large step's own part
    // b̃ F / (I + p_large b̃) is absolute (b̃ = the weights' estimate of b; any b̃ >= 0 keeps the
    // estimator unbiased, b̃ = 0 is the paper's plain F b / I).
    const double pb = o.large_step_mis ? o.large_step_probability * b_tilde : 0.0;
    record(world, c, c.current, (1.0 - a) / (I + pb), true);
    if (a > 0) record(world, c, tt, a / (It + pb), true);
    if (large && tt.valid && pb > 0) record(world, c, tt, b_tilde / (It + pb), false);
    if (c.rng.uniform_double() < a) {
      c.u = ut;
      c.current = tt;
      ++c.accepted;
    }
  }
}

void run_shooting_chain(const World& world, const BasicMethod& basic, Chain& c, long long steps,
                        const std::atomic<bool>* cancel) {
  for (long long k = 0; k < steps; ++k) {
    if ((k & 255) == 0 && cancel && cancel->load(std::memory_order_relaxed)) break;
    Transfer t = basic.map(uniform_point(c.rng));
    ++c.rays;
    ++c.steps;
    ++c.proposed;
    ++c.accepted;
    ++c.large;
    ++c.b_count;  // shooting samples are uniform in U too: their mean I is b (for b̃)
    if (t.valid) {
      c.b_sum += t.importance;
      record(world, c, t, 1.0, false);
    }
  }
}

// Per-side sums of one iteration (per unit b) and over all post-burn-in iterations.
struct SideSums {
  Rgbd main, main_ind;      // per unit b
  double c = 0, c_ind = 0;
  Rgbd main_abs, main_ind_abs;  // absolute (shooting, and the large steps' MIS part)
  double c_abs = 0, c_ind_abs = 0;
};

// Representative replacement (paper §2.4): a candidate at least as strong replaces it, a weaker
// one with probability equal to the ratio.
void offer(Representative& rep, Rgb E, Vec3 wi, float value, Rng& rng) {
  if (!(value > 0)) return;
  if (value >= rep.value || rng.uniform() * rep.value < value) rep = {E, wi, value};
}

double mean_albedo(const World& world) {
  double num = 0, den = 0;
  for (size_t i = 0; i < world.patch_count(); ++i) {
    const Material& m = world.material(i);
    double a = world.patch(i).area;
    num += a * luminance(m.kd + m.ks);
    den += a;
  }
  return den > 0 ? num / den : 0.0;
}

int auto_burn_in(double albedo, long long expected_iterations) {
  int b = albedo > 0 && albedo < 1 ? static_cast<int>(std::ceil(std::log(1e-3) / std::log(albedo))) : 40;
  b = std::clamp(b, 1, 40);
  return static_cast<int>(std::min<long long>(b, (expected_iterations * 3) / 10));
}

}  // namespace

RadianceState solve(const World& world, const SolverOptions& o, SolverStats* stats_out, const SolverCallbacks& cb) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  if (world.patch_count() == 0) fail("{}: the scene has no patches", world.scene().name);
  o.validate();

  RadianceState state(world);
  bool any_emitter = false;
  for (size_t s = 0; s < state.side_count() && !any_emitter; ++s) any_emitter = !is_black(state.emitted(s));
  if (!any_emitter) fail("{}: the scene has no emitter (no material with emission): nothing to solve", world.scene().name);

  const size_t n_sides = state.side_count();
  // K about the number of patches (ALGORITHM.md §5), but small enough that a ray budget gives
  // at least ~40 iterations, so that burn-in and averaging both have room.
  const long long K_natural = std::max<long long>(static_cast<long long>(world.patch_count()), 16384);
  const long long K = o.steps_per_iteration > 0 ? o.steps_per_iteration
                      : o.time_seconds > 0     ? K_natural
                                               : std::max<long long>(1024, std::min(K_natural, o.rays / 40));
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const bool metropolis = o.method == SolverMethod::metropolis;
  const double albedo = mean_albedo(world);
  int burn_in = o.burn_in_iterations >= 0 ? o.burn_in_iterations
                                          : (o.time_seconds > 0 ? -1 : auto_burn_in(albedo, std::max(1LL, o.rays / K)));

  std::vector<Chain> chains(static_cast<size_t>(o.chains));
  for (int k = 0; k < o.chains; ++k) chains[k].rng = Rng(o.seed, static_cast<uint64_t>(k));

  // Per-side sums: of the current iteration during burn-in (reset after each), and of all
  // post-burn-in steps afterwards (never reset) — one array serves both.
  std::vector<SideSums> sums(n_sides);
  long long total_steps = 0;  // post-burn-in steps in `total`
  SolverStats stats;
  stats.method = o.method;
  stats.patches = world.patch_count();
  stats.chains = o.chains;
  stats.threads = threads;
  stats.bytes_per_patch = RadianceState::bytes_per_patch() + 2 * sizeof(SideSums);
  tbb::task_arena arena(threads);

  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - t0).count(); };
  auto cancelled = [&] { return cb.cancel && cb.cancel->load(); };

  std::unique_ptr<BasicMethod> previous_basic;  // last iteration's mapping, for carry_over
  bool previous_was_metropolis = false;
  double b_tilde = 0;       // estimate of b for the large-step MIS weights
  double pooled_b_sum = 0;  // I over all post-burn-in large steps (b̄)
  long long pooled_b_count = 0;
  for (int it = 0;; ++it) {
    const long long remaining = o.time_seconds > 0 ? K : std::min(K, o.rays - stats.steps);
    if (remaining <= 0 || cancelled()) break;
    if (o.time_seconds > 0 && it > 0 && elapsed() >= o.time_seconds) break;
    // With a time budget and automatic burn-in, the first iteration is burn-in; the count of
    // further ones is set from its duration below.
    const bool burn = burn_in < 0 ? true : it < burn_in;
    const bool metropolis_now = metropolis && !burn;

    // ---- one iteration with frozen radiance --------------------------------------------------
    auto basic_ptr = std::make_unique<BasicMethod>(world, state);
    const BasicMethod& basic = *basic_ptr;
    if (!basic.can_shoot()) fail("{}: no patch carries power: nothing to shoot", world.scene().name);
    arena.execute([&] {
      tbb::parallel_for(0, o.chains, [&](int k) {
        Chain& c = chains[k];
        c.reset_counters();
        long long share = remaining / o.chains + (k < remaining % o.chains ? 1 : 0);
        if (metropolis_now)
          run_metropolis_chain(world, basic, previous_was_metropolis ? previous_basic.get() : nullptr, o,
                               b_tilde, c, share, cb.cancel);
        else
          run_shooting_chain(world, basic, c, share, cb.cancel);
      });
    });

    // ---- fold the deposits (in chain order) --------------------------------------------------
    IterationStats is;
    is.index = it;
    double b_sum = 0;
    long long b_count = 0;
    for (const Chain& c : chains) {
      b_sum += c.b_sum;
      b_count += c.b_count;
      is.steps += c.steps;
      is.rays += c.rays;
      stats.accepted += c.accepted;
      stats.proposed += c.proposed;
      stats.large_steps += c.large;
    }
    if (metropolis_now) {
      pooled_b_sum += b_sum;
      pooled_b_count += b_count;
    }
    const double b = metropolis_now ? (pooled_b_count > 0 ? pooled_b_sum / static_cast<double>(pooled_b_count) : 0.0)
                                    : 1.0;
    // The MIS weights of the next iteration use the latest estimate of b.
    const double b_iteration = b_count > 0 ? b_sum / static_cast<double>(b_count) : 0.0;
    b_tilde = metropolis_now ? b : b_iteration;
    is.b = b;
    is.acceptance = 0;
    {
      long long acc = 0, prop = 0;
      for (const Chain& c : chains) { acc += c.accepted; prop += c.proposed; }
      is.acceptance = prop > 0 ? static_cast<double>(acc) / prop : 0.0;
    }
    Rng fold_rng(o.seed ^ 0x9e3779b97f4a7c15ULL, 0x51ed27ULL + static_cast<uint64_t>(it));
    const auto bf = static_cast<float>(b);
    for (const Chain& c : chains)
      for (const Deposit& d : c.deposits) {
        SideSums& s = sums[d.side];
        (d.scaled ? s.main : s.main_abs) += d.main;
        (d.scaled ? s.main_ind : s.main_ind_abs) += d.main_ind;
        if (d.glossy) {
          (d.scaled ? s.c : s.c_abs) += d.dlum;
          (d.scaled ? s.c_ind : s.c_ind_abs) += d.dlum_ind;
          SideState& st = state.side(d.side);
          const float scale = d.scaled ? bf : 1.0f;
          offer(st.rep, d.E, d.wi, d.dlum * scale, fold_rng);
          offer(st.rep_ind, d.E_ind, d.wi, d.dlum_ind * scale, fold_rng);
        }
      }

    // ---- update the radiance the next iteration shoots with ----------------------------------
    if (burn_in < 0) {  // time budget: estimate the iteration count now (this one was burn-in)
      double per_iteration = std::max(elapsed(), 1e-6);
      burn_in = std::max(1, auto_burn_in(albedo, static_cast<long long>(o.time_seconds / per_iteration)));
    }
    is.burn_in = burn;
    double change = 0, power = 0;
    if (is.steps > 0) {
      if (!is.burn_in) total_steps += is.steps;
      // Estimate = (b * per-unit-b sums + absolute sums) / steps.
      auto set_from = [b](SideState& st, const SideSums& sum, double steps) {
        const double inv = 1.0 / steps;
        Rgbd m = sum.main, mi = sum.main_ind;
        m *= b;
        mi *= b;
        m += sum.main_abs;
        mi += sum.main_ind_abs;
        st.Ld = m.to_rgb(inv);
        st.Ld_ind = mi.to_rgb(inv);
        st.C = static_cast<float>((sum.c * b + sum.c_abs) * inv);
        st.C_ind = static_cast<float>((sum.c_ind * b + sum.c_ind_abs) * inv);
      };
      for (size_t s = 0; s < n_sides; ++s) {
        SideState& st = state.side(s);
        const Rgb old = st.Ld;
        if (is.burn_in) {  // this iteration's estimate alone (Jacobi), then start afresh
          set_from(st, sums[s], static_cast<double>(is.steps));
          sums[s] = SideSums{};
        } else {  // running average over all post-burn-in steps, scaled by the pooled b
          set_from(st, sums[s], static_cast<double>(total_steps));
        }
        const double area = world.patch(RadianceState::patch_of(s)).area;
        change += std::abs(luminance(st.Ld - old)) * area;
        power += luminance(st.Ld) * area;
      }
    }
    is.reflected_power = kPi * power;
    is.relative_change = power > 0 ? change / power : 0.0;
    stats.steps += is.steps;
    stats.rays += is.rays;
    stats.b = b;
    stats.iterations = it + 1;
    is.seconds = elapsed();
    stats.per_iteration.push_back(is);
    if (cb.on_iteration) cb.on_iteration(state, is);
    if (cb.on_progress)
      cb.on_progress(o.time_seconds > 0 ? std::min(1.0, is.seconds / o.time_seconds)
                                        : static_cast<double>(stats.steps) / static_cast<double>(o.rays));
    previous_basic = std::move(basic_ptr);
    previous_was_metropolis = metropolis_now;
    if (is.steps == 0) {
      log::warn("{}: no chain found a ray that transfers light; stopping", world.scene().name);
      break;
    }
  }
  stats.burn_in_iterations = std::max(0, std::min(burn_in, stats.iterations));
  stats.interrupted = cancelled();
  stats.seconds = elapsed();
  stats.rays_per_second = stats.seconds > 0 ? static_cast<double>(stats.rays) / stats.seconds : 0.0;
  stats.acceptance_rate = stats.proposed > 0 ? static_cast<double>(stats.accepted) / stats.proposed : 0.0;
  if (stats_out) *stats_out = std::move(stats);
  return state;
}

}  // namespace metrolux

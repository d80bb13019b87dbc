// The iteration driver of Metropolis iteration and plain stochastic ray shooting (paper §2,
// docs/DESIGN.md §4-7). solve() runs iterations in four phases:
//
//   1. shoot    with the radiance frozen, a BasicMethod (the mapping u -> transfer) is built
//               and every chain runs its share of the iteration's K steps in parallel
//               (transfer_chain.h: the Metropolis chain of metropolis_chain.h, or plain
//               shooting during burn-in and for --method shooting);
//   2. fold     one thread folds the chains' deposits in chain order into the per-side sums and
//               the representatives, and pools the uniform samples' I into b̄
//               (deposit_fold.h; docs/DESIGN.md §5.3, §7.2);
//   3. update   the factors b, 1/n that Ld, Ld_ind, C, C_ind are read with from the sums: the
//               running average over all post-burn-in steps, or during burn-in this iteration's
//               estimate alone (docs/DESIGN.md §7.3; burn_in.h decides which iterations are
//               burn-in, §7.4); the next mapping is brought up to date in place from the sides
//               the fold changed (the state's change log, radiance_state.h): every phase costs
//               what the iteration touched, not the number of sides;
//   4. report   the iteration's stats, the callbacks, the stopping test.
//
// A NOTE ON b. The paper's b = Lum(Σ Ld) only reproduces itself (docs/DESIGN.md §5.3): chains
// deposit per unit b, and the sums are scaled by b̄, the mean of I over all uniform samples of U
// (large steps, chain starts) since the burn-in, which converges as the radiance does.
//
// DETERMINISM (docs/DESIGN.md §7.6). Chain k uses Rng(seed, k) and a fixed share of the steps;
// deposits are folded in chain order with representative decisions from an RNG seeded by
// (seed, iteration). The result depends on the seed and the chain count only.
#include "metrolux/solver/solver.h"

#include "metrolux/solver/burn_in.h"
#include "metrolux/solver/chain_exchange.h"
#include "metrolux/solver/deposit_fold.h"
#include "metrolux/solver/transfer_chain.h"
#include "metrolux/util/cluster.h"
#include "metrolux/util/check.h"
#include "metrolux/scene/lights.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"
#include "metrolux/util/timer.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

namespace metrolux {

SolverMethod parse_solver_method(const std::string& name) {
  if (name == "metropolis") return SolverMethod::metropolis;
  if (name == "shooting") return SolverMethod::shooting;
  fail("unknown solver method '{}' (expected metropolis or shooting)", name);
}

const char* to_string(SolverMethod m) { return m == SolverMethod::metropolis ? "metropolis" : "shooting"; }

namespace {

using Clock = std::chrono::steady_clock;

// Throws metrolux::Error for options out of range and for a world with nothing to solve.
void check_inputs(const World& world, const SolverOptions& o, const RadianceState& state) {
  if (world.patch_count() == 0) fail("{}: the scene has no patches", world.scene().name);
  o.validate();
  bool any_emitter = false;
  for (size_t s = 0; s < state.side_count() && !any_emitter; ++s) any_emitter = !is_black(state.emitted(s));
  // Point and spot lights reach the solution through the sides they light (World::emission);
  // coarse patches may have none of their sample points in a narrow spot's cone: nothing to
  // solve, but the image pass lights such a scene per pixel (docs/DESIGN.md §2.7).
  if (!any_emitter && !world.point_lights().empty()) return;
  if (!any_emitter)
    fail("{}: the scene has no emitter (no material with emission): nothing to solve; {}", world.scene().name,
         how_to_add_light());
}

// K (docs/DESIGN.md §7.1): about the number of patches, but small enough that a ray budget gives
// at least ~40 iterations, so that burn-in and averaging both have room.
long long steps_per_iteration(const World& world, const SolverOptions& o) {
  if (o.steps_per_iteration > 0) return o.steps_per_iteration;
  const long long natural = std::max<long long>(static_cast<long long>(world.patch_count()), 16384);
  return o.time_seconds > 0 ? natural : std::max<long long>(1024, std::min(natural, o.rays / 40));
}

int thread_count(const SolverOptions& o) {
  return o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

std::vector<TransferChain> make_chains(const SolverOptions& o) {
  std::vector<TransferChain> chains(static_cast<size_t>(o.chains));
  const ChainParameters parameters{o.large_step_probability, o.small_step_size};
  for (int k = 0; k < o.chains; ++k)
    chains[k].chain = MetropolisChain<Transfer>(Rng(o.seed, static_cast<uint64_t>(k)), parameters);
  return chains;
}

// The driver's state across iterations; solve() below runs its phases.
class IterationDriver {
 public:
  IterationDriver(const World& world, const SolverOptions& o, const SolverCallbacks& cb, RadianceState& state,
                  bool seeded)
      : world_(world),
        o_(o),
        cb_(cb),
        state_(state),
        K_(steps_per_iteration(world, o)),
        burn_in_(o, mean_albedo(world), K_, seeded ? kSeededStartError : 1.0),
        chains_(make_chains(o)),
        fold_(state),
        arena_(thread_count(o)) {
    stats_.method = o.method;
    stats_.patches = world.patch_count();
    stats_.chains = o.chains;
    stats_.threads = thread_count(o);
    // The state, the sums and the mappings as they were allocated: finish().
  }

  double elapsed() const { return seconds_since(t0_); }
  bool cancelled() const { return cb_.cancel && cb_.cancel->load(); }

  // Steps of iteration `it`, or 0 when the budget is spent or the run was cancelled (on any rank
  // of a job: chain_exchange.h).
  long long steps_for(int it) const { return agreed_steps(local_steps_for(it)); }
  long long local_steps_for(int it) const {
    if (cancelled()) return 0;
    if (o_.time_seconds > 0) return it > 0 && elapsed() >= o_.time_seconds ? 0 : K_;
    return std::max(0LL, std::min(K_, o_.rays - stats_.steps));
  }
  static long long agreed_steps(long long steps) {
    return cluster::distributed() && cluster::max_over_ranks(steps <= 0 ? 1 : 0) ? 0 : steps;
  }

  bool burn_in(int it) const { return burn_in_.is_burn_in(it); }

  // Phase 1: every chain runs its share of `steps` on the frozen radiance.
  void shoot(long long steps, bool metropolis_now) {
    // The mapping is rebuilt in place (no allocation, no page faults); what the chains' carry-over
    // needs of the last one was remembered at the end of the last iteration's steps.
    arena_.execute([&] {
      if (!basic_)
        basic_ = std::make_unique<BasicMethod>(world_, state_, static_cast<size_t>(K_));
      else
        basic_->rebuild();
    });
    if (!basic_->can_shoot()) fail("{}: no patch carries power: nothing to shoot", world_.scene().name);
    const BasicMethod* previous = previous_was_metropolis_ ? previous_basic_.get() : nullptr;
    // docs/DESIGN.md §6.5; built on basic_, rebuilt in place every Metropolis iteration.
    ReceiverConnection* connection = nullptr;
    if (metropolis_now && (o_.connection_share > 0 || o_.gathering_share > 0 || o_.area_floor_quantile > 0)) {
      if (connection_)
        arena_.execute([&] { connection_->rebuild(); });
      else
        connection_ = std::make_unique<ReceiverConnection>(
            world_, state_, *basic_, o_.area_floor_quantile,
            o_.receiver_complement ? 1 - o_.connection_share - o_.gathering_share : 0.0);
      connection = connection_.get();
    }
    const MetropolisStepOptions mso = metropolis_step_options(o_, b_estimate_.b_tilde(), connection);
    arena_.execute([&] {
      tbb::parallel_for(0, o_.chains, [&](int k) {
        if (!owns_chain(k)) return;  // another rank's (chain_exchange.h)
        const long long share = steps / o_.chains + (k < steps % o_.chains ? 1 : 0);
        if (metropolis_now)
          run_metropolis_steps(world_, *basic_, previous, mso, chains_[k], share, cb_.cancel);
        else
          run_shooting_steps(world_, *basic_, chains_[k], share,
                             o_.method == SolverMethod::shooting && o_.stratified_shooting, cb_.cancel);
      });
    });
    exchange_chain_results(chains_);  // every chain's deposits and tally on every rank
    // Before the update changes the state the mapping may read its glossy sources from.
    std::vector<UnitPoint> points;
    if (metropolis_now)
      for (const TransferChain& c : chains_)
        if (c.chain.has_state()) points.push_back(c.chain.point());
    previous_basic_ = std::make_unique<BasicMethod>(basic_->remembered(points));
  }

  // Phase 2: the chains' tallies and deposits, in chain order; returns b of the iteration.
  double fold(int it, bool metropolis_now, ChainTally& tally) {
    for (const TransferChain& c : chains_) tally += c.tally;
    const double b = b_estimate_.add_iteration(tally.uniform, metropolis_now);
    Rng fold_rng(o_.seed ^ 0x9e3779b97f4a7c15ULL, 0x51ed27ULL + static_cast<uint64_t>(it));
    if (tally.steps > 0) {  // (a fold of nothing would end the burn-in estimate it replaces)
      fold_.begin(state_);
      for (const TransferChain& c : chains_) fold_.add(c.deposits, b, fold_rng, state_);
      fold_.end(state_);
    }
    burn_in_.iteration_ended(cluster::from_root(elapsed()));  // rank 0's clock in a job
    return b;
  }

  // Phase 3.
  DepositFold::Update update(double b, long long steps, bool burn_in) {
    DepositFold::Update u;
    arena_.execute([&] { u = fold_.update(state_, b, steps, burn_in); });
    return u;
  }

  // Phase 4: stats and callbacks; returns false if the solve must stop.
  bool report(IterationStats is, const ChainTally& tally, bool metropolis_now) {
    is.seconds = elapsed();
    stats_.steps += tally.steps;
    stats_.rays += tally.rays;
    stats_.accepted += tally.accepted;
    stats_.proposed += tally.proposed;
    stats_.large_steps += tally.large_steps;
    stats_.b = is.b;
    stats_.iterations = is.index + 1;
    stats_.per_iteration.push_back(is);
    if (cb_.on_iteration) cb_.on_iteration(state_, is);
    if (cb_.on_progress)
      cb_.on_progress(o_.time_seconds > 0 ? std::min(1.0, is.seconds / o_.time_seconds)
                                          : static_cast<double>(stats_.steps) / static_cast<double>(o_.rays));
    previous_was_metropolis_ = metropolis_now;
    if (tally.steps > 0) return true;
    log::warn(
        "{}: no chain found a ray that transfers light (do the emitters face the scene? an emitter lights "
        "the side its winding normal points to); stopping",
        world_.scene().name);
    return false;
  }

  SolverStats finish() {
    // The state, the sums, the mapping and the receiver connection as allocated.
    double bytes = state_.bytes_per_patch();
    if (basic_) bytes += basic_->bytes_per_patch();
    if (connection_) bytes += connection_->bytes_per_patch();
    stats_.bytes_per_patch = static_cast<size_t>(std::lround(bytes));
    stats_.burn_in_iterations = burn_in_.count_among(stats_.iterations);
    stats_.interrupted = cancelled();
    stats_.seconds = elapsed();
    stats_.rays_per_second = stats_.seconds > 0 ? static_cast<double>(stats_.rays) / stats_.seconds : 0.0;
    stats_.acceptance_rate = stats_.proposed > 0 ? static_cast<double>(stats_.accepted) / stats_.proposed : 0.0;
    return std::move(stats_);
  }

 private:
  const Clock::time_point t0_ = Clock::now();
  const World& world_;
  const SolverOptions& o_;
  const SolverCallbacks& cb_;
  RadianceState& state_;
  const long long K_;
  BurnInPolicy burn_in_;
  std::vector<TransferChain> chains_;
  DepositFold fold_;
  NormalisationEstimate b_estimate_;
  tbb::task_arena arena_;
  std::unique_ptr<BasicMethod> basic_;           // this iteration's mapping, rebuilt in place
  std::unique_ptr<BasicMethod> previous_basic_;  // what the chains' carry-over needs of the last one
  bool previous_was_metropolis_ = false;
  std::unique_ptr<ReceiverConnection> connection_;  // a Metropolis iteration's, rebuilt in place
  SolverStats stats_;
};

}  // namespace

RadianceState solve(const World& world, const SolverOptions& o, SolverStats* stats_out, const SolverCallbacks& cb,
                    const RadianceState* start) {
  if (start && &start->world() != &world) fail("solve: the starting state belongs to another world");
  RadianceState state = start ? *start : RadianceState(world);
  check_inputs(world, o, state);
  ReproductionScope reproduction(fmt::format("solving '{}' (method {}, seed {}, {} chains)", world.scene().name,
                                             to_string(o.method), o.seed, o.chains));
  IterationDriver driver(world, o, cb, state, start != nullptr);
  for (int it = 0;; ++it) {
    const long long steps = driver.steps_for(it);
    if (steps <= 0) break;
    reproduction.set_iteration(it);
    IterationStats is;
    is.index = it;
    is.burn_in = driver.burn_in(it);
    const bool metropolis_now = o.method == SolverMethod::metropolis && !is.burn_in;

    driver.shoot(steps, metropolis_now);  // 1. the chains' steps, radiance frozen
    ChainTally tally;
    is.b = driver.fold(it, metropolis_now, tally);                               // 2. deposits into sums, b̄
    const DepositFold::Update u = driver.update(is.b, tally.steps, is.burn_in);  // 3. Ld, C
    is.steps = tally.steps;                                                      // 4. report
    is.rays = tally.rays;
    is.acceptance = tally.proposed > 0 ? static_cast<double>(tally.accepted) / tally.proposed : 0.0;
    is.reflected_power = u.reflected_power;
    is.relative_change = u.relative_change;
    CHECK_MSG(std::isfinite(is.reflected_power), "reflected power {} after the update", is.reflected_power);
    if (!driver.report(is, tally, metropolis_now)) break;
  }
  if (stats_out) *stats_out = driver.finish();
  state.materialize();  // the values as they are, read with b = 0, n = 1 (radiance_state.h)
  return state;
}

}  // namespace metrolux

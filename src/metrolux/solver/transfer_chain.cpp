// One chain's steps in an iteration (docs/DESIGN.md §6.2-6.3, §5.4, §5.5).
#include "metrolux/solver/transfer_chain.h"

#include "metrolux/util/check.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace metrolux {

ChainTally& ChainTally::operator+=(const ChainTally& o) {
  steps += o.steps;
  rays += o.rays;
  proposed += o.proposed;
  accepted += o.accepted;
  large_steps += o.large_steps;
  uniform += o.uniform;
  return *this;
}

namespace {

constexpr int kStartCandidates = 1024;  // valid uniform candidates of the importance resampling
constexpr int kStartMaxDraws = 100000;  // draws before a chain gives up for this iteration

bool cancelled(long long step, const std::atomic<bool>* cancel) {
  return (step & 255) == 0 && cancel && cancel->load(std::memory_order_relaxed);
}

void begin_iteration(TransferChain& c) {
  c.deposits.clear();
  c.tally = ChainTally{};
}

// One point of the chain's independent proposal (docs/DESIGN.md §6.5): a connection with
// probability connection_share, a gathering step with probability gathering_share, else uniform
// in U (connection.h); mapped with one ray. Returns the transfer (invalid for a void proposal)
// and its density Q(u) = s_u + s_c q_c(u) + s_g q_g(u).
struct IndependentSample : ChainCandidate<Transfer> {
  // importance: the chain's target at u (I, or I with the area floor); density: Q(u).
  int rays = 1;  // rays the draw counts: the mapping's, and a gathering step's own
  // Back to a void proposal (u and the transfer's other fields left as they are: a proposal with
  // importance 0 is neither accepted nor deposited), without building and copying a whole sample.
  void clear() {
    sample.valid = false;
    importance = 0;
    density = 1;
    rays = 1;
  }
};

double independent_density(const MetropolisStepOptions& o, const Transfer& t) {
  if (!o.connection) return 1.0;
  return 1 - o.connection_share - o.gathering_share +
         o.connection->receiver_driven_density(t, o.connection_share, o.gathering_share);
}

double chain_target(const MetropolisStepOptions& o, const Transfer& t) {
  return o.connection ? o.connection->target(t) : (t.valid ? static_cast<double>(t.importance) : 0.0);
}

// The chain's stratified sequence (nullptr when not stratified), scrambled by two numbers of its
// Rng when first needed and continued from there on (docs/DESIGN.md §6.6); nothing is drawn when
// not stratified, so the unstratified chain is unchanged.
StratifiedSequence* chain_sequence(bool stratified, TransferChain& c) {
  if (!stratified) return nullptr;
  if (!c.sequence) {
    Rng& rng = c.chain.rng();
    const uint64_t hi = rng.next_u32();
    c.sequence.emplace(hi << 32 | rng.next_u32());
  }
  return &*c.sequence;
}

// The numbers of an independent step: from the chain's stratified sequence if there is one
// (docs/DESIGN.md §6.6), else from the chain's Rng.
template <int D>
std::array<double, D> independent_numbers(StratifiedSequence* seq, StratifiedSequence::Stream stream, Rng& rng) {
  if (seq) return seq->next<D>(stream);
  std::array<double, D> v{};
  for (double& x : v) x = rng.uniform_double();
  return v;
}

// The technique and numbers of an independent draw, from the chain's stratified sequence or its
// Rng (the choice, then the technique's numbers): a uniform one's u in s, or a receiver-driven
// one's numbers in d (then it returns true; d is sampled by ReceiverConnection::sample_many).
bool draw_numbers(const MetropolisStepOptions& o, Rng& rng, StratifiedSequence* seq, IndependentSample& s,
                  ReceiverConnection::Draw& d) {
  using S = StratifiedSequence;
  const double r = o.connection ? independent_numbers<1>(seq, S::kChoice, rng)[0] : 1.0;
  const bool connect = r < o.connection_share, gather = !connect && r < o.connection_share + o.gathering_share;
  if (!connect && !gather) {
    s.u = independent_numbers<4>(seq, S::kUniform, rng);
    return false;
  }
  d = ReceiverConnection::Draw{};
  d.v = independent_numbers<5>(seq, connect ? S::kConnection : S::kGathering, rng);
  d.gathering = gather;
  s.rays += gather ? 1 : 0;
  return true;
}

// The proposal half of one independent draw: its technique and numbers, and u (a gathering step
// casts its own ray here). `receiver` is the receiving side a receiver-driven draw must reach
// (kAnySide for a uniform one). Returns false for a void draw (no u).
constexpr uint32_t kAnySide = ~0u;
bool propose_independent(const MetropolisStepOptions& o, Rng& rng, StratifiedSequence* seq, IndependentSample& s,
                         uint32_t& receiver) {
  receiver = kAnySide;
  ReceiverConnection::Draw d;
  if (!draw_numbers(o, rng, seq, s, d)) return true;
  o.connection->sample_many(std::span<ReceiverConnection::Draw>(&d, 1));
  if (d.ok) s.u = d.u;
  receiver = d.side;
  return d.ok;
}

// The evaluation half of any proposal, independent or small: its transfer t (void if a
// receiver-driven draw's ray did not reach its receiver: something in between), the chain's
// target and Q at it.
void evaluate_proposal(const MetropolisStepOptions& o, const Transfer& t, uint32_t receiver, IndependentSample& s) {
  if (receiver == kAnySide || !t.valid || t.side == receiver)
    s.sample = t;
  else
    s.sample = Transfer{};
  s.importance = chain_target(o, s.sample);
  if (s.importance > 0) s.density = independent_density(o, s.sample);
}

IndependentSample draw_independent(const BasicMethod& basic, const MetropolisStepOptions& o, Rng& rng,
                                   StratifiedSequence* seq) {
  IndependentSample s;
  uint32_t receiver = kAnySide;
  if (propose_independent(o, rng, seq, s, receiver)) evaluate_proposal(o, basic.map(s.u), receiver, s);
  return s;
}

// Counts an independent sample towards b = ∫ I du: I/Q (0 for no transfer).
void add_to_b(ImportanceSum& sum, const IndependentSample& s) {
  ++sum.count;
  if (s.importance > 0 && s.density > 0) sum.sum += s.importance / s.density;
}

// The chain's first state by importance resampling: among kStartCandidates valid independent
// samples, one with probability proportional to I/Q (a weighted reservoir of size 1), so that
// it starts close to the stationary density I/b. Every candidate counts towards b. Returns
// false if kStartMaxDraws draws found no valid one.
//
// The candidates come from the chain's Rng even when the steps are stratified: how many are drawn
// depends on their own validity (a stopping time), which leaves the sum of I/Q unbiased for
// independent draws (Wald) but not for the stratified points, each of which depends on the
// earlier ones (docs/DESIGN.md §6.6).
bool start_by_resampling(const BasicMethod& basic, const MetropolisStepOptions& o, TransferChain& c) {
  Rng& rng = c.chain.rng();
  double weight_sum = 0;
  int valid = 0;
  for (int i = 0; i < kStartMaxDraws && valid < kStartCandidates; ++i) {
    const IndependentSample s = draw_independent(basic, o, rng, nullptr);
    c.tally.rays += s.rays;
    add_to_b(c.tally.uniform, s);
    if (!(s.importance > 0)) continue;
    ++valid;
    const double w = s.importance / s.density;
    weight_sum += w;
    if (rng.uniform_double() * weight_sum < w) c.chain.set_state(s.u, s.sample, s.importance, s.density);
  }
  return valid > 0;
}

// The radiance changed: carries the state over to this iteration's mapping and re-evaluates it
// with one ray. Returns false (state cleared) if it no longer gives a transfer.
bool carry_state_over(const BasicMethod& basic, const BasicMethod* previous, const MetropolisStepOptions& o,
                      TransferChain& c) {
  const UnitPoint u = previous ? basic.carry_over(c.chain.point(), *previous) : c.chain.point();
  const Transfer t = basic.map(u);
  ++c.tally.rays;
  const double target = chain_target(o, t);
  if (!(target > 0)) {
    c.chain.clear_state();
    return false;
  }
  c.chain.set_state(u, t, target, independent_density(o, t));
  return true;
}

}  // namespace

MetropolisStepOptions metropolis_step_options(const SolverOptions& so, double b_tilde,
                                              const ReceiverConnection* connection) {
  MetropolisStepOptions o;
  o.large_step_mis = so.large_step_mis;
  o.b_tilde = b_tilde;
  o.local_small_steps = so.local_small_steps;
  o.connection = connection;
  o.connection_share = connection ? so.connection_share : 0.0;
  o.gathering_share = connection ? so.gathering_share : 0.0;
  o.stratified = so.stratified_independent_steps;
  return o;
}

namespace {

// The chain's target in the solver (MetropolisChain::run_steps): the independent proposals of a
// block drawn in step order and mapped together (the receiver-driven ones sampled together,
// ReceiverConnection::sample_many, then one BasicMethod::map_batch for all), a small step drawn
// and mapped from the state, and each step's deposits (rejected samples reused, paper §1.1; large-
// step MIS, docs/DESIGN.md §5.4) and counts.
class SolverTarget {
 public:
  static constexpr size_t kBlock = BasicMethod::kBatch;
  static_assert(256 % kBlock == 0, "the cancel check falls on block starts");

  SolverTarget(const World& world, const BasicMethod& basic, const MetropolisStepOptions& options, TransferChain& c,
               const std::atomic<bool>* cancel)
      : world_(world),
        basic_(basic),
        o_(options),
        c_(c),
        cancel_(cancel),
        seq_(chain_sequence(options.stratified, c)),
        pb_(options.large_step_mis ? c.chain.parameters().large_step_probability * options.b_tilde : 0.0) {}

  // The state's weights, recorded as one deposit when the chain moves or the iteration ends.
  void start_held() { held_.start(world_, c_.chain.sample()); }
  void flush_held() { held_.flush(c_.deposits); }

  bool stop(long long step) const { return cancelled(step, cancel_); }

  // Block step i's technique and numbers (the receiver-driven ones sampled in map_independent).
  void draw_independent(size_t i, Rng& rng) {
    drawn_[i].clear();
    receiver_[i] = kAnySide;
    proposed_[i] = true;
    if (draw_numbers(o_, rng, seq_, drawn_[i], draws_[n_draws_])) draw_step_[n_draws_++] = static_cast<uint8_t>(i);
  }

  void map_independent(std::span<const bool> independent) {
    if (n_draws_ > 0) o_.connection->sample_many(std::span<ReceiverConnection::Draw>(draws_.data(), n_draws_));
    for (size_t k = 0; k < n_draws_; ++k) {
      const size_t i = draw_step_[k];
      proposed_[i] = draws_[k].ok;
      if (draws_[k].ok) drawn_[i].u = draws_[k].u;
      receiver_[i] = draws_[k].side;
    }
    n_draws_ = 0;
    size_t batched = 0;
    for (size_t i = 0; i < independent.size(); ++i) {
      if (!independent[i] || !proposed_[i]) continue;
      batch_u_[batched] = drawn_[i].u;
      batch_index_[batched++] = static_cast<uint32_t>(i);
    }
    basic_.map_batch(std::span<const UnitPoint>(batch_u_.data(), batched),
                     std::span<Transfer>(batch_t_.data(), batched));
    if (o_.connection)
      for (size_t j = 0; j < batched; ++j) o_.connection->prefetch_density(batch_t_[j]);
    for (size_t j = 0; j < batched; ++j)
      evaluate_proposal(o_, batch_t_[j], receiver_[batch_index_[j]], drawn_[batch_index_[j]]);
  }

  IndependentSample& independent(size_t i) { return drawn_[i]; }

  // A small step from the state: the paper's box, or with local_small_steps the same box with u1
  // kept inside the current source's CDF interval (docs/DESIGN.md §6.1); mapped with one ray.
  IndependentSample& small_step(const MetropolisChain<Transfer>& chain, Rng& rng) {
    small_.clear();
    const double size = chain.parameters().small_step_size;
    if (o_.local_small_steps) {
      const SourceDistribution& cdf = basic_.source_distribution();
      const size_t src = chain.sample().source;
      small_.u = perturb_in_interval(chain.point(), cdf.cdf(src), cdf.pmf(src), size, rng);
    } else {
      small_.u = perturb(chain.point(), size, rng);
    }
    evaluate_proposal(o_, basic_.map(small_.u), kAnySide, small_);
    return small_;
  }

  // The step's counts and deposits: (1 - a) on the state, a on the proposal, each divided by its
  // density; with large-step MIS the balance-heuristic mixture of the chain's I/b and the
  // independent steps' p_large Q, plus the independent step's own absolute part (docs/DESIGN.md
  // §5.4; pb = 0 gives the paper's plain b F / I). The state's part is held until the chain moves;
  // the proposal's two parts make one deposit, or start the held one if the chain moved there.
  void record(const ChainStep& s, const IndependentSample& p) {
    c_.tally.rays += p.rays;
    ++c_.tally.steps;
    ++c_.tally.proposed;
    if (s.independent) {
      ++c_.tally.large_steps;
      add_to_b(c_.tally.uniform, p);
    }
    const double It = p.importance, Qt = p.density;
    const double w_proposal = s.acceptance > 0 ? s.acceptance / (It + pb_ * Qt) : 0.0;
    const double w_own = s.independent && It > 0 && pb_ > 0 ? o_.b_tilde / (It + pb_ * Qt) : 0.0;
    held_.add((1.0 - s.acceptance) / (s.importance + pb_ * s.density));
    if (s.moved) {
      ++c_.tally.accepted;
      held_.flush(c_.deposits);
      held_.start(world_, p.sample, w_proposal, w_own);
    } else if (It > 0) {
      record_deposit(world_, p.sample, w_proposal, w_own, c_.deposits);
    }
  }

 private:
  const World& world_;
  const BasicMethod& basic_;
  const MetropolisStepOptions& o_;
  TransferChain& c_;
  const std::atomic<bool>* cancel_;
  StratifiedSequence* seq_;
  double pb_;
  StateDeposit held_;
  std::array<bool, kBlock> proposed_{};
  std::array<ReceiverConnection::Draw, kBlock> draws_;
  std::array<uint8_t, kBlock> draw_step_{};
  size_t n_draws_ = 0;
  std::array<IndependentSample, kBlock> drawn_;
  IndependentSample small_;
  std::array<uint32_t, kBlock> receiver_{}, batch_index_{};
  std::array<UnitPoint, kBlock> batch_u_;
  std::array<Transfer, kBlock> batch_t_;
};

}  // namespace

void run_metropolis_steps(const World& world, const BasicMethod& basic, const BasicMethod* previous,
                          const MetropolisStepOptions& options, TransferChain& c, long long steps,
                          const std::atomic<bool>* cancel) {
  begin_iteration(c);
  SolverTarget target(world, basic, options, c, cancel);  // draws the stratified sequence's seed first
  if (c.chain.has_state()) carry_state_over(basic, previous, options, c);
  if (!c.chain.has_state() && !start_by_resampling(basic, options, c)) return;
  target.start_held();
  c.chain.run_steps<SolverTarget::kBlock>(steps, target);
  target.flush_held();
}

void run_shooting_steps(const World& world, const BasicMethod& basic, TransferChain& c, long long steps,
                        bool stratified, const std::atomic<bool>* cancel) {
  begin_iteration(c);
  Rng& rng = c.chain.rng();
  StratifiedSequence* seq = chain_sequence(stratified, c);
  // Batches of independent steps (BasicMethod::map_batch): the same points in the same order as
  // one at a time, so the same deposits in the same order. 256 is a multiple of the batch size:
  // the cancel check falls on batch starts.
  static_assert(256 % BasicMethod::kBatch == 0);
  std::array<UnitPoint, BasicMethod::kBatch> u;
  std::array<Transfer, BasicMethod::kBatch> t;
  for (long long k = 0; k < steps; k += BasicMethod::kBatch) {
    if (cancelled(k, cancel)) break;
    const size_t n = static_cast<size_t>(std::min<long long>(BasicMethod::kBatch, steps - k));
    for (size_t i = 0; i < n; ++i) u[i] = independent_numbers<4>(seq, StratifiedSequence::kUniform, rng);
    basic.map_batch(std::span<const UnitPoint>(u.data(), n), std::span<Transfer>(t.data(), n));
    for (size_t i = 0; i < n; ++i) {
      ++c.tally.rays;
      ++c.tally.steps;
      ++c.tally.proposed;
      ++c.tally.accepted;
      ++c.tally.large_steps;
      c.tally.uniform.add(t[i]);  // shooting samples are uniform in U too: their mean I is b (for b̃)
      if (t[i].valid) record_deposit(world, t[i], 0.0, 1.0, c.deposits);
    }
  }
}

}  // namespace metrolux

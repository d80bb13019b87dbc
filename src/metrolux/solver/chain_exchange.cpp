// Every chain's deposits and tally to every rank (chain_exchange.h; docs/DESIGN.md §13).
#include "metrolux/solver/chain_exchange.h"

#include "metrolux/util/cluster.h"
#include "metrolux/util/error.h"

#include <cstring>
#include <string>
#include <type_traits>

namespace metrolux {

namespace {

static_assert(std::is_trivially_copyable_v<Deposit> && std::is_trivially_copyable_v<GlossyDeposit> &&
              std::is_trivially_copyable_v<ChainTally>);

template <typename T>
void put(std::string& out, const T* p, size_t n) {
  out.append(reinterpret_cast<const char*>(p), n * sizeof(T));
}
template <typename T>
void take(const std::string& in, size_t& at, T* p, size_t n) {
  if (in.size() - at < n * sizeof(T)) fail("solver: a rank sent a truncated chain record");
  std::memcpy(static_cast<void*>(p), in.data() + at, n * sizeof(T));
  at += n * sizeof(T);
}

}  // namespace

bool owns_chain(int k) { return cluster::size() == 1 || k % cluster::size() == cluster::rank(); }

uint64_t exchange_chain_results(std::vector<TransferChain>& chains) {
  if (!cluster::distributed()) return 0;
  // This rank's chains in chain order: tally, deposit count, glossy count, the deposits.
  std::string blob;
  for (size_t k = 0; k < chains.size(); ++k) {
    if (!owns_chain(static_cast<int>(k))) continue;
    const TransferChain& c = chains[k];
    const uint64_t counts[2] = {c.deposits.deposits.size(), c.deposits.glossy.size()};
    put(blob, &c.tally, 1);
    put(blob, counts, 2);
    put(blob, c.deposits.deposits.data(), c.deposits.deposits.size());
    put(blob, c.deposits.glossy.data(), c.deposits.glossy.size());
  }
  const uint64_t before = cluster::bytes_sent();
  const std::vector<std::string> all = cluster::all_gather(blob);
  const int ranks = cluster::size();
  for (int r = 0; r < ranks; ++r) {
    if (r == cluster::rank()) continue;
    const std::string& in = all[static_cast<size_t>(r)];
    size_t at = 0;
    for (size_t k = static_cast<size_t>(r); k < chains.size(); k += static_cast<size_t>(ranks)) {
      TransferChain& c = chains[k];
      uint64_t counts[2] = {0, 0};
      take(in, at, &c.tally, 1);
      take(in, at, counts, 2);
      c.deposits.deposits.resize(counts[0]);
      c.deposits.glossy.resize(counts[1]);
      take(in, at, c.deposits.deposits.data(), counts[0]);
      take(in, at, c.deposits.glossy.data(), counts[1]);
    }
    if (at != in.size()) fail("solver: rank {} sent {} bytes more than its chains' records", r, in.size() - at);
  }
  return cluster::bytes_sent() - before;
}

}  // namespace metrolux

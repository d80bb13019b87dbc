#pragma once
// The chains of a solve divided among the ranks of a job (docs/DESIGN.md §13; util/cluster.h):
// chain k runs on rank k % ranks only, which alone keeps its state (its Metropolis state, Rng and
// stratified sequence); after an iteration's steps every rank receives every chain's deposits and
// tally (exchange_chain_results), so that every rank folds all of them in chain order exactly as
// one process does (solver.cpp's fold), and every rank's radiance state, b̄ and mapping are the
// same bits as one process's. Nothing is reduced in floating point: the fold adds the deposits
// in the order it always does. What crosses the network per iteration is the deposits (36 bytes
// each, 56 more on a glossy receiver; about one per step that transfers light, coalesced while a
// Metropolis chain stays) and a tally per chain: proportional to the steps, not to the sides.
#include "metrolux/solver/transfer_chain.h"

#include <cstdint>
#include <vector>

namespace metrolux {

// Whether this rank runs chain k (true for every chain in a job of one process).
bool owns_chain(int k);

// Replaces the deposits and tally of every chain this rank does not own by those of its owner
// (collective: every rank calls it once per iteration, after its chains' steps). Returns the bytes
// this rank sent. Nothing happens in a job of one process.
uint64_t exchange_chain_results(std::vector<TransferChain>& chains);

}  // namespace metrolux

#pragma once
// Automatic patches (docs/DESIGN.md §2.1), the default of `--patches auto`: the patch size follows the
// scene and the ray budget, small triangles stay as they are, big faces are split, and after a
// short first solve the patches whose radiance differs significantly from a neighbour's are
// refined before the real solve.
//
//   1. Budget: N = clamp(rays / rays_per_patch, min_patches, max_patches) patches, where rays is
//      the solver's ray budget (or time_seconds * nominal_rays_per_second for a time budget).
//   2. Coarse patches for a pilot: the largest triangles are bisected first (conforming LEPP,
//      tessellate's target count) to N / coarse_factor patches, and none stays above
//      max_face_factor * A_total / N; triangles smaller than that are kept as they are (a mesh
//      of 250k small triangles is left alone, a room of single quads is split).
//   3. (Skipped, with 4 and 5, if the pilot's patches are already more than N / 2: such a mesh
//      is finer than the budget resolves.) Pilot solve with pilot_fraction of the ray budget (plain shooting, same
//      seed, by rays); for a time budget, pilot_fraction of the time, and N is then recomputed from the pilot's
//      measured rays per second (times time_rate_factor) over the rest of the time, the final
//      solve's (time_seconds is the solver's share of a run: callers that also run an image pass
//      in the same budget pass only what the solver gets).
//   4. Refinement: a patch is marked if, across an edge shared with a neighbour facing the same
//      way, the reflected luminances Ld of the same side differ by more than `contrast`
//      (relative to their mean) and by more than k_sigma noise sigmas (shooting's hits follow the
//      power: hits_i = pilot rays * A_i L_i / sum A L, relative variance 1 / hits_i), and it is
//      larger than min_area_fraction * A_total / N. Marked patches are split to
//      refine_area_fraction of their size (refine_triangles), at most refine_fraction times the
//      coarse count of them, the strongest contrasts first: small patches along shadow and
//      contact edges and around bright spots.
//   5. The rest is split to N patches, largest first (tessellate's target count).
//   6. Carry-over: every final patch starts with the state (Ld, Ld_ind, C, C_ind and the
//      representatives of both sides) of the pilot patch it was split from (parent_triangles),
//      and the final solve starts from that state (solve()'s `start`) with a shorter burn-in
//      (burn_in.h, kSeededStartError). The start is only where the iteration begins: the burn-in
//      iterations and their averages are discarded as in a solve from scratch, so the estimator
//      is unchanged; the pilot's rays buy a shorter burn-in instead of being lost.
// Everything is deterministic for a given seed and chain count (the pilot is thread-independent
// like every solve), except that a time budget makes the pilot's length wall-clock dependent.
#include "metrolux/solver/solver.h"

#include <memory>
#include <optional>

namespace metrolux {

struct AutoPatchOptions {
  double rays_per_patch = 64;  // ray budget per final patch
  long long min_patches = 2000, max_patches = 400000;
  // Turns a time budget into rays for the pilot's patches: low on purpose (Metropolis on many
  // patches on 2 shared cores), so the pilot's patches stay coarse; N then follows the pilot.
  double nominal_rays_per_second = 1e5;
  // A time budget: the pilot runs pilot_fraction of the time, and N follows from its measured
  // rate times this (the final Metropolis solve on finer patches casts fewer rays per second).
  double time_rate_factor = 0.3;
  long long coarse_factor = 8;             // the pilot's patches: N / coarse_factor
  double max_face_factor = 8;              // no pilot patch above this times A_total / N
  double pilot_fraction = 0.2;             // of the ray budget, for the pilot solve
  double contrast = 0.3;                   // relative luminance difference that marks a patch
  double k_sigma = 3;                      // ... and that many noise sigmas
  double min_area_fraction = 0.05;         // no refinement below this fraction of A_total / N
  double refine_area_fraction = 1.0 / 16;  // marked patches are split to this fraction
  double refine_fraction = 0.5;            // at most this many marked patches per coarse patch,
  long long refine_per_budget = 32;        // and at most N / this many (each adds about 16-60 patches)
};

struct AutoPatchStats {
  long long budget_patches = 0;  // N
  double max_area = 0;           // A_total / N (the mean final patch area)
  size_t input_triangles = 0, initial_patches = 0, marked = 0, final_patches = 0;  // initial: the pilot's
  size_t carried_patches = 0;  // final patches whose start state came from a pilot patch
  long long pilot_rays = 0;
  double pilot_seconds = 0, seconds = 0;  // pilot solve; everything (tessellation, pilot, refinement)
  bool interrupted = false;               // cancel was set during the pilot (no refinement was done)
};

// The world for `scene` with automatic patches for a solve with `solver` options (their budget,
// method, seed, chains, threads; the pilot uses plain shooting). cancel (optional) stops the
// pilot early (the refinement then uses what it has).
// (On the heap: a World must not be moved, its ray caster points into its own mesh.)
// world_options.contacts applies to the pilot's world and the final one (their tessellation
// options are ignored: the patches are made here).
// start (optional): set to the pilot's state carried over to the returned world (step 6), to be
// passed to solve() as its start; left empty if there was no pilot or it was interrupted.
std::unique_ptr<World> build_auto_patch_world(Scene scene, const SolverOptions& solver,
                                              const AutoPatchOptions& options = {}, AutoPatchStats* stats = nullptr,
                                              const std::atomic<bool>* cancel = nullptr,
                                              const WorldOptions& world_options = {},
                                              std::optional<RadianceState>* start = nullptr);

// Step 1 only: the patch budget N for a solver budget.
long long auto_patch_budget(const SolverOptions& solver, const AutoPatchOptions& options = {});

// Step 6: for every triangle of `fine` (coarse split by bisection, in any order), the triangle of
// `coarse` that contains its centroid, has its material and faces its way (normals within about
// 8°), the nearest to its plane if several do; UINT32_MAX if none does.
std::vector<uint32_t> parent_triangles(const TriangleMesh& coarse, const TriangleMesh& fine);

// Step 4 on a solved state: the patches to refine (sorted), at most max_marked of them.
std::vector<uint32_t> patches_to_refine(const RadianceState& state, long long pilot_rays, double min_area,
                                        const AutoPatchOptions& options, size_t max_marked);

}  // namespace metrolux

#include "metrolux/render/patch_view.h"

#include "metrolux/util/error.h"
#include "metrolux/util/rng.h"
#include "metrolux/util/timer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <thread>

namespace metrolux {

VertexRadiance vertex_radiance_of(const RadianceState& state, float crease_angle_deg) {
  std::vector<Rgb> front, back;
  state.main_radiance_by_side(front, back);
  const World& world = state.world();
  return make_vertex_radiance(world.mesh(), front, back, crease_angle_deg, world.open_areas(true),
                              world.open_areas(false));
}

Image render_patch_view(const World& world, const Camera& camera, const RadianceState& state,
                        const VertexRadiance& radiance, const PatchViewOptions& options, PatchViewStats* stats) {
  if (options.spp < 1) fail("patch view: samples per pixel must be >= 1 (got {})", options.spp);
  if (camera.width <= 0 || camera.height <= 0)
    fail("patch view: image size must be positive (got {}x{})", camera.width, camera.height);
  const auto start = std::chrono::steady_clock::now();
  const int w = camera.width, h = camera.height;
  Image image(w, h);
  std::atomic<int> rows_done{0};
  std::atomic<bool> stopped{false};

  auto shade = [&](Vec3 dir) -> Rgb {
    Ray ray;
    ray.org = camera.eye;
    ray.dir = dir;
    Hit hit;
    if (!is_finite(dir) || !world.caster().intersect(ray, hit)) return Rgb{0.0f};
    if (options.smooth) return radiance.at(hit.prim, hit.front, hit.b1, hit.b2);
    return state.main_radiance(side_index(hit.prim, hit.front));
  };

  auto render_rows = [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      if (options.cancel && options.cancel->load(std::memory_order_relaxed)) {
        stopped = true;
        return;
      }
      for (int x = 0; x < w; ++x) {
        if (options.spp == 1) {
          image.at(x, y) = shade(camera.ray_direction(x + 0.5f, y + 0.5f));
          continue;
        }
        Rng rng(options.seed, static_cast<uint64_t>(y) * w + x);
        Rgbd sum;
        for (int s = 0; s < options.spp; ++s) {
          float jx = rng.uniform(), jy = rng.uniform();
          sum += shade(camera.ray_direction(x + jx, y + jy));
        }
        image.at(x, y) = sum.to_rgb(1.0 / options.spp);
      }
      ++rows_done;
    }
  };

  int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  std::atomic<bool> done{false};
  std::thread worker([&] {
    arena.execute([&] { tbb::parallel_for(tbb::blocked_range<int>(0, h, 4), render_rows); });
    done = true;
  });
  while (!done) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (options.on_progress) options.on_progress(static_cast<double>(rows_done) / h);
  }
  worker.join();
  if (options.on_progress) options.on_progress(static_cast<double>(rows_done) / h);

  if (stats) {
    stats->rays = static_cast<long long>(rows_done.load()) * w * options.spp;
    stats->seconds = seconds_since(start);
    stats->interrupted = stopped.load();
  }
  return image;
}

}  // namespace metrolux

// Embree 3 backend of RayCaster (raycaster.h): one process-wide device, one scene per mesh with
// a single indexed triangle geometry (prim id = triangle index = patch id).
//
// Memory (docs/DESIGN.md §2.1): the geometry shares the mesh's own vertex and index
// arrays (rtcSetSharedGeometryBuffer) when the vertex array carries the padding Embree needs, and
// meshes above kCompactTriangles use the compact (indexed, triangle4i) BVH leaves, which keep vertex
// indices instead of vertex copies: 20 instead of 44 bytes a triangle in the leaves, for some
// traversal speed. The device's memory monitor counts what Embree allocates, so memory_bytes()
// reports what the BVH really holds.
#include "metrolux/raycast/raycaster.h"
#include "metrolux/raycast/ray_counter.h"
#include "metrolux/raycast/ray_check.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cassert>
#include <cstring>
#include <mutex>

namespace metrolux {
namespace {

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unrecognised error";
}

// Embree calls this on every error (from the thread that caused it). It must not throw (it is
// called from C code), so it only logs; callers check rtcGetDeviceError after the calls that can
// fail and throw metrolux::Error there.
void on_device_error(void* /*user*/, RTCError code, const char* message) {
  log::warn("Embree: {}: {}", error_name(code), message ? message : "");
}

// Throws metrolux::Error if the device has a pending error (rtcGetDeviceError clears it).
void check_device(RTCDevice device, const char* what) {
  RTCError code = rtcGetDeviceError(device);
  if (code != RTC_ERROR_NONE) fail("Embree: {} failed: {}", what, error_name(code));
}

// Bytes the process-wide device holds now and the most it held (Embree reports every allocation
// and release to the memory monitor below, before or after the fact).
std::atomic<long long> g_embree_bytes{0};
std::atomic<long long> g_embree_peak{0};
bool on_memory(void* /*user*/, ssize_t bytes, bool /*post*/) {
  const long long now = g_embree_bytes.fetch_add(bytes) + bytes;
  long long peak = g_embree_peak.load();
  while (now > peak && !g_embree_peak.compare_exchange_weak(peak, now)) {
  }
  return true;  // never refuse an allocation
}

// The process-wide device, created on first use (the function-local static makes creation
// thread-safe). Never released: it lives until exit, as Embree's own tutorials do.
RTCDevice shared_device() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d) fail("Embree: cannot create a device: {}", error_name(rtcGetDeviceError(nullptr)));
    rtcSetDeviceErrorFunction(d, on_device_error, nullptr);
    rtcSetDeviceMemoryMonitorFunction(d, on_memory, nullptr);
    return d;
  }();
  return device;
}

class EmbreeCaster final : public RayCaster {
 public:
  // Above this many triangles the BVH leaves index the shared vertices instead of copying them.
  static constexpr size_t kCompactTriangles = 1'000'000;
  // Rays per Embree stream call of the batch queries.
  static constexpr size_t kStream = 64;

  explicit EmbreeCaster(const TriangleMesh& mesh, const HitFilter* filter) : mesh_(mesh), filter_(filter) {
    RTCDevice device = shared_device();
    const long long bytes_before = g_embree_bytes.load();
    scene_ = rtcNewScene(device);
    check_device(device, "rtcNewScene");
    const bool compact = mesh.triangle_count() > kCompactTriangles;
    // ROBUST: watertight traversal of shared edges.
    rtcSetSceneFlags(scene_, compact ? RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_COMPACT : RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    if (mesh.triangle_count() > 0) add_triangles(device, mesh);  // an empty scene never hits
    rtcCommitScene(scene_);
    bytes_ = static_cast<size_t>(std::max(0LL, g_embree_bytes.load() - bytes_before));
    RTCError code = rtcGetDeviceError(device);
    if (code != RTC_ERROR_NONE) {
      rtcReleaseScene(scene_);
      fail("Embree: building the BVH over {} triangles failed: {}", mesh.triangle_count(), error_name(code));
    }
  }

  ~EmbreeCaster() override {
    rtcReleaseScene(scene_);
    if (size_t n = rejected_.load(); n > 1) log::warn("Embree caster: {} non-finite rays were rejected in total", n);
  }

  bool intersect(const Ray& ray, Hit& hit) const override {
    if (!accept(ray)) return false;
    count_ray();
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    fill(ray, rh);
    rtcIntersect1(scene_, &context, &rh);
    return answer(ray, rh, hit);
  }

  // Embree's stream query (rtcIntersect1M) in chunks of kStream rays: it answers each ray as
  // rtcIntersect1 would (the solver's results are bit-identical either way; tests/raycast) and,
  // flagged incoherent, is ~10% faster than rtcIntersect1 in a loop on the solver's rays
  // (docs/RESULTS.md, throughput). Flagged coherent (camera rays), Embree traces the stream as packets.
  void intersect_many(std::span<const Ray> rays, std::span<Hit> hits, RayCoherence coherence) const override {
    alignas(64) RTCRayHit rh[kStream];
    uint32_t index[kStream];
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = coherence == RayCoherence::coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT
                                                        : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    for (size_t begin = 0; begin < rays.size(); begin += kStream) {
      const size_t end = std::min(rays.size(), begin + kStream);
      unsigned m = 0;
      for (size_t i = begin; i < end; ++i) {
        hits[i] = Hit{};
        if (!accept(rays[i])) continue;
        count_ray();
        fill(rays[i], rh[m]);
        index[m++] = static_cast<uint32_t>(i);
      }
      rtcIntersect1M(scene_, &context, rh, m, sizeof(RTCRayHit));
      for (unsigned k = 0; k < m; ++k) answer(rays[index[k]], rh[k], hits[index[k]]);
    }
  }

  // rtcOccluded1M flagged incoherent, in chunks of kStream rays; a ray with a skipped triangle
  // is answered by occluded (a closest-hit query), as are rays Embree must not see (blocked 0).
  void occluded_many(std::span<const Ray> rays, std::span<uint8_t> blocked) const override {
    alignas(64) RTCRay r[kStream];
    uint32_t index[kStream];
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    for (size_t begin = 0; begin < rays.size(); begin += kStream) {
      const size_t end = std::min(rays.size(), begin + kStream);
      unsigned m = 0;
      for (size_t i = begin; i < end; ++i) {
        if (rays[i].skip != UINT32_MAX || !ray_is_castable(rays[i])) {
          blocked[i] = occluded(rays[i]) ? 1 : 0;
          continue;
        }
        count_ray();
        fill(rays[i], r[m]);
        index[m++] = static_cast<uint32_t>(i);
      }
      rtcOccluded1M(scene_, &context, r, m, sizeof(RTCRay));
      // rtcOccluded1M sets tfar to -inf for every ray that found something.
      for (unsigned k = 0; k < m; ++k) blocked[index[k]] = r[k].tfar == -std::numeric_limits<float>::infinity() ? 1 : 0;
    }
  }

  size_t memory_bytes() const override { return bytes_; }

  bool occluded(const Ray& ray) const override {
    if (ray.skip != UINT32_MAX) {  // which triangle blocks it matters: a closest-hit query
      Hit hit;
      return intersect(ray, hit);
    }
    if (!accept(ray)) return false;
    count_ray();
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay r;
    fill(ray, r);
    rtcOccluded1(scene_, &context, &r);
    // rtcOccluded1 sets tfar to -inf when something was found.
    return r.tfar == -std::numeric_limits<float>::infinity();
  }

 private:
  // One indexed triangle geometry over the whole mesh (geomID 0, primID = triangle index).
  void add_triangles(RTCDevice device, const TriangleMesh& mesh) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!geom) {
      rtcReleaseScene(scene_);
      check_device(device, "rtcNewGeometry");
      fail("Embree: rtcNewGeometry failed");
    }
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    if (filter_) {  // alpha masks: the same filter for closest hits and occlusion
      rtcSetGeometryUserData(geom, const_cast<HitFilter*>(filter_));
      rtcSetGeometryIntersectFilterFunction(geom, &EmbreeCaster::filter_hits);
      rtcSetGeometryOccludedFilterFunction(geom, &EmbreeCaster::filter_hits);
    }
    static_assert(sizeof(Vec3) == 3 * sizeof(float));
    static_assert(sizeof(mesh.triangles[0]) == 3 * sizeof(uint32_t));
    // Embree reads the last vertex with a 16-byte load: the mesh's array can be shared if its
    // capacity leaves room for that (World pads it; see pad_for_ray_caster in raycaster.h).
    if (mesh.positions.capacity() > mesh.positions.size()) {
      rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions.data(), 0,
                                 sizeof(Vec3), mesh.vertex_count());
      rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.triangles.data(), 0,
                                 3 * sizeof(uint32_t), mesh.triangle_count());
      check_device(device, "sharing the mesh's buffers");
      rtcCommitGeometry(geom);
      rtcAttachGeometry(scene_, geom);
      rtcReleaseGeometry(geom);
      return;
    }
    // rtcSetNewGeometryBuffer over-allocates vertex buffers so that the last vertex can be read
    // with a 16-byte load (the padding Embree requires after a FLOAT3 buffer).
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                 3 * sizeof(float), mesh.vertex_count()));
    auto* indices = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                   3 * sizeof(uint32_t), mesh.triangle_count()));
    if (!vertices || !indices) {
      rtcReleaseGeometry(geom);
      rtcReleaseScene(scene_);
      check_device(device, "allocating the geometry buffers");
      fail("Embree: cannot allocate buffers for {} vertices, {} triangles", mesh.vertex_count(), mesh.triangle_count());
    }
    std::memcpy(vertices, mesh.positions.data(), mesh.vertex_count() * sizeof(Vec3));
    // (the filter, if any, was set above)
    std::memcpy(indices, mesh.triangles.data(), mesh.triangle_count() * 3 * sizeof(uint32_t));
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);
    rtcReleaseGeometry(geom);
  }

  // Embree's filter callback: a candidate hit on a cut-out triangle that the HitFilter rejects is
  // made invalid, and traversal goes on past it.
  static void filter_hits(const RTCFilterFunctionNArguments* args) {
    const auto* filter = static_cast<const HitFilter*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] != -1) continue;
      const uint32_t prim = RTCHitN_primID(args->hit, args->N, i);
      if (!filter->cut_out(prim)) continue;
      if (!filter->keeps(prim, RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i))) args->valid[i] = 0;
    }
  }

  // The hit of `ray` from Embree's first answer `rh`: that answer, or, if it is the skipped
  // triangle, the closest hit past it (past_skip); false (hit untouched) if none.
  bool answer(const Ray& ray, const RTCRayHit& rh, Hit& hit) const {
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID && rh.hit.primID == ray.skip) return past_skip(ray, rh.ray.tfar, hit);
    return read_hit(ray, rh, hit);
  }

  // The closest hit of `ray` beyond its skipped triangle, which Embree found first at t_skip:
  // the same ray queried again from just past t_skip (not counted as another ray). The skipped
  // triangle's plane meets the ray once, so only that triangle is lost, and anything closer
  // would have been found first. Rare when tnear clears the origin's rounding (raycaster.h).
  bool past_skip(const Ray& ray, float t_skip, Hit& hit) const {
    Ray again = ray;
    for (int tries = 0; tries < 4; ++tries) {
      again.tnear = std::nextafter(t_skip, std::numeric_limits<float>::infinity());
      if (!(again.tnear < again.tfar)) return false;
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      RTCRayHit rh;
      fill(again, rh);
      rtcIntersect1(scene_, &context, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
      if (rh.hit.primID != ray.skip) return read_hit(ray, rh, hit);
      t_skip = rh.ray.tfar;
    }
    return false;
  }

  // False for rays Embree must never see (Debian's Embree aborts on NaN); asserts in debug
  // builds, counts and warns once in all builds.
  bool accept(const Ray& ray) const {
    if (ray_is_castable(ray)) return true;
    assert(!"non-finite or zero-direction ray sent to the Embree caster");
    if (rejected_.fetch_add(1) == 0)
      log::warn(
          "Embree caster: rejected a non-finite ray (org {} {} {}, dir {} {} {}, t [{}, {}]); "
          "treated as a miss",
          ray.org.x, ray.org.y, ray.org.z, ray.dir.x, ray.dir.y, ray.dir.z, ray.tnear, ray.tfar);
    return false;
  }

  static void fill(const Ray& ray, RTCRayHit& rh) {
    fill(ray, rh.ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  }

  // The hit of `ray` from Embree's answer; false (hit untouched) if none.
  static bool read_hit(const Ray& ray, const RTCRayHit& rh, Hit& hit) {
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit.prim = rh.hit.primID;
    hit.t = rh.ray.tfar;
    // Embree's (u, v) are the weights of vertices 1 and 2: p = (1-u-v) p0 + u p1 + v p2.
    hit.b1 = rh.hit.u;
    hit.b2 = rh.hit.v;
    // Facing from Embree's unnormalised geometric normal Ng, which for a triangle is
    // (p1-p0)x(p2-p0), the orientation of TriangleMesh::cross_normal (checked: triangle
    // (0,0,0),(1,0,0),(0,1,0) gives Ng = +z; tests/raycast compare against the brute-force
    // caster). Reading it costs nothing, where recomputing it from the mesh costs three dependent
    // vertex loads per hit; the two can only disagree in sign for rays within rounding of grazing.
    hit.front = ray.dir.x * rh.hit.Ng_x + ray.dir.y * rh.hit.Ng_y + ray.dir.z * rh.hit.Ng_z < 0.0f;
    return true;
  }

  static void fill(const Ray& ray, RTCRay& r) {
    r.org_x = ray.org.x;
    r.org_y = ray.org.y;
    r.org_z = ray.org.z;
    r.tnear = ray.tnear;
    r.dir_x = ray.dir.x;
    r.dir_y = ray.dir.y;
    r.dir_z = ray.dir.z;
    r.time = 0.0f;
    r.tfar = ray.tfar;
    r.mask = 0xFFFFFFFFu;
    r.id = 0;
    r.flags = 0;
  }

  const TriangleMesh& mesh_;
  const HitFilter* filter_ = nullptr;
  RTCScene scene_ = nullptr;
  size_t bytes_ = 0;  // what the device allocated for this scene (BVH and any buffer copies)
  mutable std::atomic<size_t> rejected_{0};
};

}  // namespace

void pad_for_ray_caster(TriangleMesh& mesh) {
  if (mesh.positions.capacity() <= mesh.positions.size()) mesh.positions.reserve(mesh.positions.size() + 1);
}

std::unique_ptr<RayCaster> make_embree_caster(const TriangleMesh& mesh, const HitFilter* filter) {
  return std::make_unique<EmbreeCaster>(mesh, filter);
}

}  // namespace metrolux

#include "metrolux/bench/bench_report.h"

#include "metrolux/util/version.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace metrolux {
namespace {

nlohmann::json optional_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

// A finite number in JSON, or null (JSON has no NaN or infinity).
nlohmann::json number_json(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

std::string budget_text(const MethodBudget& b) {
  if (b.kind == MethodBudget::Kind::time) return fmt::format("{:g} s", b.value);
  return fmt::format("{:g}M rays", b.value * 1e-6);
}

std::string ratio_text(const std::optional<double>& v) { return v ? fmt::format("{:.3f}", *v) : "—"; }

}  // namespace

nlohmann::json ratio_to_raw_json(const ScoredRun& r) {
  if (!(r.raw_mrays_per_s > 0) || !(r.run.mrays_per_s > 0)) return nullptr;
  return r.run.mrays_per_s / r.raw_mrays_per_s;
}

nlohmann::json bench_report_json(const BenchReport& report) {
  nlohmann::json refs = nlohmann::json::array();
  for (const ReferenceRecord& r : report.references)
    refs.push_back({{"scene", r.scene},
                    {"path", r.path},
                    {"spp", r.spp},
                    {"width", r.width},
                    {"height", r.height},
                    {"from_cache", r.from_cache},
                    {"seconds", r.seconds}});
  nlohmann::json rows = nlohmann::json::array();
  for (const ScoredRun& s : report.runs) {
    const MethodRun& r = s.run;
    rows.push_back({{"scene", s.scene},
                    {"method", r.method},
                    {"budget_kind", to_string(r.budget.kind)},
                    {"budget", r.budget.value},
                    {"seconds", r.seconds},
                    {"solver_seconds", r.solver_seconds},
                    {"image_seconds", r.image_seconds},
                    {"solver_time_budget", r.solver_time_budget},
                    {"image_spp", r.image_spp},
                    {"steps", r.steps},
                    {"rays", r.rays},
                    {"camera_samples", r.camera_samples},
                    {"path_passes", r.path_passes},
                    {"mrays_per_s", r.mrays_per_s},
                    {"raw_mrays_per_s", s.raw_mrays_per_s},
                    {"ratio_to_raw", ratio_to_raw_json(s)},
                    {"rmse", number_json(s.error.rmse)},
                    {"rel_mse", number_json(s.error.rel_mse)},
                    {"mae", number_json(s.error.mae)},
                    {"nonfinite_pixels", s.error.nonfinite}});
  }
  nlohmann::json ratios = nlohmann::json::array();
  for (const ErrorRatio& e : error_ratios(report.runs, report.reference_spp))
    ratios.push_back({{"scene", e.scene},
                      {"budget_kind", to_string(e.kind)},
                      {"budget", e.budget},
                      {"metropolis_over_shooting", optional_json(e.metropolis_over_shooting)},
                      {"metropolis_over_path", optional_json(e.metropolis_over_path)},
                      {"reference_noise", number_json(e.reference_noise)},
                      {"metropolis_over_path_net", optional_json(e.metropolis_over_path_net)}});
  return {{"bench", "compare"},
          {"metrolux_version", kVersion},
          {"settings", report.settings},
          {"references", refs},
          {"rows", rows},
          {"ratios", ratios},
          {"total_seconds", report.total_seconds}};
}

std::string bench_report_markdown(const BenchReport& report) {
  std::string md;
  md += "| scene | method | budget | wall s | rays | Mrays/s | × raw | spp | camera samples | RMSE | relMSE |\n";
  md += "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const ScoredRun& s : report.runs) {
    const MethodRun& r = s.run;
    const bool path = r.method == "path";
    const nlohmann::json ratio = ratio_to_raw_json(s);
    // spp: the image pass's, or the path tracer's mean samples per pixel.
    const double pixels = std::max(1.0, static_cast<double>(s.error.pixels));
    const std::string spp =
        path ? fmt::format("{:.0f}", static_cast<double>(r.camera_samples) / pixels) : fmt::format("{}", r.image_spp);
    md += fmt::format("| {} | {} | {} | {:.2f} | {} | {} | {} | {} | {} | {:.4g} | {:.4g} |\n", s.scene, r.method,
                      budget_text(r.budget), r.seconds, fmt::format("{}", r.rays), fmt::format("{:.2f}", r.mrays_per_s),
                      ratio.is_null() ? "—" : fmt::format("{:.2f}", ratio.get<double>()), spp, r.camera_samples,
                      s.error.rmse, s.error.rel_mse);
  }
  md +=
      "\n| scene | budget | relMSE metropolis / shooting | relMSE metropolis / path | reference noise | "
      "metropolis / path, net of it |\n";
  md += "|---|---|---:|---:|---:|---:|\n";
  for (const ErrorRatio& e : error_ratios(report.runs, report.reference_spp)) {
    MethodBudget b;
    b.kind = e.kind;
    b.value = e.budget;
    md += fmt::format("| {} | {} | {} | {} | {} | {} |\n", e.scene, budget_text(b),
                      ratio_text(e.metropolis_over_shooting), ratio_text(e.metropolis_over_path),
                      e.reference_noise > 0 ? fmt::format("{:.3g}", e.reference_noise) : "—",
                      ratio_text(e.metropolis_over_path_net));
  }
  return md;
}

}  // namespace metrolux

// report.html for `lidcal run`: one self-contained page (no network, no external
// assets; images inlined as data: URIs, the k(θ) plots as inline SVG) built from
// what the run wrote into its output folder.
#pragma once

#include <filesystem>
#include <string>

namespace lidcal::cli {

// Reads calibration.json, measurements.json and, when present, rig.json and
// validation.json plus the overlay PNGs (eye crops come from the measure
// overlays) from `out_dir`, and the photos from `photos_dir` (for the CG eye
// beside each photo's eye, report_cg.h). Returns the HTML text
// (deterministic: no dates, fixed ordering). Throws InputError when a file it
// needs is unreadable.
std::string RenderReport(const std::filesystem::path& out_dir, const std::string& subject,
                         const std::filesystem::path& photos_dir);

}  // namespace lidcal::cli

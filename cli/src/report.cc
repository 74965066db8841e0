#include "report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lidcal/core/error.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/json_io.h"
#include "lidcal/fit/rig.h"
#include "lidcal/measure/measure.h"
#include "report_cg.h"
#include "report_html.h"
#include "report_plots.h"

namespace lidcal::cli {
namespace fs = std::filesystem;
namespace {

// Thesis Table 4.2 (MODEL.md §6): vertical tip displacement at ±15°, mm, up positive.
const std::map<std::string, std::pair<double, double>> kTable42 = {{"right_upper", {2.1, -3.0}},
                                                                   {"left_upper", {1.8, -2.9}},
                                                                   {"right_lower", {0.8, -1.4}},
                                                                   {"left_lower", {1.2, -1.5}}};
const char* kMuscles[] = {"right_upper", "right_lower", "left_upper", "left_lower"};

std::string Base64(const std::vector<unsigned char>& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (size_t i = 0; i < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned>(in[i]) << 16) |
                       (i + 1 < in.size() ? static_cast<unsigned>(in[i + 1]) << 8 : 0u) |
                       (i + 2 < in.size() ? static_cast<unsigned>(in[i + 2]) : 0u);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}

// An <img> of `image`, at most `max_width` px wide, as an inline JPEG or PNG.
std::string Img(const cv::Mat& image, int max_width, bool png, const std::string& alt) {
  if (image.empty()) return "<p class=missing>(image missing: " + Escape(alt) + ")</p>";
  cv::Mat shown = image;
  if (image.cols > max_width) {
    const double s = static_cast<double>(max_width) / image.cols;
    cv::resize(image, shown, cv::Size(), s, s, cv::INTER_AREA);
  }
  std::vector<unsigned char> bytes;
  if (png) {
    cv::imencode(".png", shown, bytes);
  } else {
    cv::imencode(".jpg", shown, bytes, {cv::IMWRITE_JPEG_QUALITY, 85});
  }
  return "<img alt=\"" + Escape(alt) + "\" src=\"data:image/" + (png ? "png" : "jpeg") +
         ";base64," + Base64(bytes) + "\">";
}

// Tolerances the report's figures are marked against.
// A board photo's corner fit: a corner found to a tenth of a pixel on a flat
// board leaves an RMS well under this; more is a bent or blurred board or a
// wrong corner.
constexpr double kBoardRmsTolPx = 0.5;
// The measure stage's displacement accuracy on rendered truth (its bench's bar:
// a median error of at most 0.05 mm), added in quadrature to a measured
// displacement's own 1σ; a figure within twice that passes.
constexpr double kMeasureAccuracyMm = 0.05;
double TolMm(double sigma_mm) {
  return 2 * std::sqrt(sigma_mm * sigma_mm + kMeasureAccuracyMm * kMeasureAccuracyMm);
}

// The vertical 1σ of the displacement a fit residual or a validation
// comparison names by its `source` ("displacements[i]") and muscle, from
// measurements.json; 0 when it names none.
double SigmaYMm(const Json& meas, const std::string& source, const std::string& muscle) {
  const std::string head = "displacements[";
  if (source.rfind(head, 0) != 0 || source.back() != ']' || !meas.contains("displacements"))
    return 0;
  const std::string digits = source.substr(head.size(), source.size() - head.size() - 1);
  if (digits.empty() || digits.size() > 6 ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    return 0;
  const size_t i = std::stoul(digits);
  const Json& d = meas["displacements"];
  const std::string key = muscle + "_sigma_mm";
  if (!d.is_array() || i >= d.size() || !d[i].contains(key) || !d[i][key].is_array() ||
      d[i][key].size() != 2 || !d[i][key][1].is_number())
    return 0;
  return d[i][key][1].get<double>();
}

// The mark beside a figure: within its tolerance, or worth a look.
std::string Mark(bool within) {
  return within ? "<span class=ok>✓ within</span>" : "<span class=warn>✗ look</span>";
}

Json Load(const fs::path& p) { return ParseJson(ReadFileBytes(p, kMaxJsonBytes), p.string()); }

}  // namespace

std::string RenderReport(const fs::path& out_dir, const std::string& subject,
                         const fs::path& photos_dir) {
  const Json cal = Load(out_dir / "calibration.json");
  const Json meas = Load(out_dir / "measurements.json");
  const JsonView cal_v(cal, (out_dir / "calibration.json").string());
  const JsonView meas_v(meas, (out_dir / "measurements.json").string());
  const bool has_rig = fs::exists(out_dir / "rig.json");
  const bool has_val = fs::exists(out_dir / "validation.json");
  std::vector<std::string> warnings;

  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
    << "<title>lidcal report: " << Escape(subject) << "</title><style>"
    << "body{font-family:system-ui,sans-serif;margin:1.5em;max-width:1300px;color:#222}"
    << "h1{font-size:1.5em}h2{margin-top:1.6em;border-bottom:1px solid #ddd}"
    << "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 7px;"
    << "text-align:right}th{background:#f3f3f3}td.l,th.l{text-align:left}"
    << "img{max-width:100%;height:auto}.grid{display:flex;flex-wrap:wrap;gap:10px}"
    << ".eyes{display:grid;gap:6px 8px;align-items:start}.colhead{font-weight:bold}"
    << ".rowhead{font-size:.85em}.rowhead details img{width:auto;max-width:60vw}"
    << ".eye img{width:100%}.eye details[open] img{width:auto;max-width:none}"
    << ".eye summary{list-style:none;cursor:zoom-in}.eye "
       "summary::-webkit-details-marker{display:none}"
    << ".warn{color:#b71c1c}.ok{color:#1b5e20}.missing{color:#b71c1c}figure{margin:0}"
    << "figcaption{font-size:.85em;color:#555}</style></head><body>\n";
  h << "<h1>lidcal report: " << Escape(subject) << "</h1>\n";

  // Scale.
  h << "<h2>Scale (board)</h2>\n";
  const double mm_per_px = cal_v.Get("mm_per_px").Number();
  const double sigma = cal_v.Get("mm_per_px_sigma").Number();
  h << "<p><b>" << Num(mm_per_px, 6) << " mm/px</b> ± " << std::setprecision(2) << sigma
    << " (1σ), i.e. " << Num(1 / mm_per_px, 2) << " px/mm at the board centre";
  if (cal_v.Has("camera")) h << "; camera intrinsics estimated from the board views";
  h << ".</p>\n<div class=grid>";
  for (const JsonView& im : cal_v.Get("images").Elements()) {
    const std::string file = im.Get("file").String();
    h << "<figure>"
      << Img(cv::imread(
                 (out_dir / "overlays" / (fs::path(file).stem().string() + "_board.png")).string()),
             640, false, file)
      << "<figcaption>" << Escape(file) << ": " << im.Get("inliers").Int() << " points, RMS "
      << Num(im.Get("reprojection_rms_px").Number(), 3) << " px (tolerance "
      << Num(kBoardRmsTolPx, 1) << " px) "
      << Mark(im.Get("reprojection_rms_px").Number() <= kBoardRmsTolPx) << "</figcaption></figure>";
  }
  h << "</div>\n";
  for (const JsonView& w : cal_v.Get("warnings").Elements()) warnings.push_back(w.String());

  // Photos. A lid under the measure's low_confidence (its provenance's, else
  // the default) is marked low.
  double low_confidence = measure::kLowConfidence;
  if (meas.contains("provenance") && meas["provenance"].contains("options") &&
      meas["provenance"]["options"].contains("low_confidence") &&
      meas["provenance"]["options"]["low_confidence"].is_number())
    low_confidence = meas["provenance"]["options"]["low_confidence"].get<double>();
  // One row per gaze photo, one column per eye: the photo's crop and, with a
  // rig and its mesh, the CG eye (the deformed mesh drawn at the same pixels)
  // beside it.
  const CgViews cg(out_dir / "rig.json", photos_dir, cal, meas);
  const bool with_cg = has_rig && cg.available();
  h << "<h2>Gaze photos</h2>\n<p>Eyes: " << Escape(meas_v.Get("eye_source").String()) << ". ";
  if (with_cg) {
    h << "Beside each eye, the CG eye: the rig's mesh deformed at the photo's gaze, seen from the "
         "camera (aligned by the board plane and the 0° lid tips). Over both: the measured "
         "margins (green upper, yellow lower, ○ tips) and the predicted ones (magenta, + tips): "
         "the 0° photo's margins moved by the rig. ";
  } else if (has_rig) {
    h << "(No CG eye: " << Escape(cg.why()) << ".) ";
  }
  h << "Click an eye (or \"whole photo\") for the measure overlay at full size. In the measure "
       "overlay: green: upper margin, yellow: lower margin, red ×: tips, white ◇: pupil-line "
       "points, magenta □: canthi, blue: iris and pupil, grey box: the eye's region.</p>\n";
  const int eye_px = 260;
  h << "<div class=eyes style=\"grid-template-columns:12em repeat(" << (with_cg ? 4 : 2) << ","
    << eye_px << "px)\"><div></div>";
  for (const char* side : {"right", "left"}) {
    h << "<div class=colhead>" << side << " eye" << (with_cg ? ": photo" : "") << "</div>";
    if (with_cg) h << "<div class=colhead>" << side << " eye: CG</div>";
  }
  size_t image_index = 0;
  for (const JsonView& im : meas_v.Get("images").Elements()) {
    const std::string file = im.Get("file").String();
    const cv::Mat overlay = cv::imread(
        (out_dir / "overlays" / (fs::path(file).stem().string() + "_lids.png")).string());
    const std::vector<double> shift = im.Get("head_shift_px").Numbers(2);
    const double shift_mm = std::hypot(shift[0], shift[1]) * mm_per_px;
    if (shift_mm > 0.5)
      warnings.push_back(file + ": large head motion, " + Num(shift_mm, 2) +
                         " mm from the 0° photo");
    h << "<div class=rowhead><b>" << Escape(file) << "</b><br>gaze "
      << Num(im.Get("gaze_deg").Number(), 1) << "° (" << Escape(im.Get("role").String())
      << ")<br>head shift " << Num(shift[0], 2) << ", " << Num(shift[1], 2) << " px"
      << "<details><summary>whole photo</summary>" << Img(overlay, 1200, false, file)
      << "</details></div>";
    const std::array<CgEye, 2> cg_eyes =
        with_cg ? cg.Eyes(image_index, eye_px) : std::array<CgEye, 2>{};
    for (int side_index = 0; side_index < 2; ++side_index) {
      const char* side = side_index == 0 ? "right" : "left";
      const JsonView eye = im.Get("eyes").Get(side);
      const std::vector<double> roi = eye.Get("roi").Numbers(4);
      std::ostringstream caption;
      for (const char* lid : {"upper", "lower"}) {
        const JsonView m = eye.Get(lid);
        if (m.Get("tip_px").IsNull()) {
          caption << "<span class=warn>" << lid << ": " << Escape(m.Get("reason").String())
                  << "</span><br>";
          warnings.push_back(file + ": " + side + " " + lid +
                             " not measured: " + m.Get("reason").String());
        } else {
          // (A low confidence's warning, with its reasons, comes with
          // measurements.json's warnings below.)
          const double c = m.Get("confidence").Number();
          caption << lid << " confidence " << Num(c, 2);
          if (c < low_confidence) caption << " <span class=warn>(low)</span>";
          caption << "<br>";
        }
      }
      cv::Mat crop;
      const cv::Rect r(static_cast<int>(roi[0]), static_cast<int>(roi[1]), static_cast<int>(roi[2]),
                       static_cast<int>(roi[3]));
      if (!overlay.empty() && r.area() > 0)
        crop = overlay(r & cv::Rect(0, 0, overlay.cols, overlay.rows));
      const std::string alt = file + ", " + side + " eye";
      const std::string full = Img(crop, 1600, false, alt + ", measure overlay, full size");
      if (!with_cg) {
        h << "<figure class=eye><details><summary>" << Img(crop, eye_px, false, alt) << "</summary>"
          << full << "</details><figcaption>" << caption.str() << "</figcaption></figure>";
        continue;
      }
      const CgEye& views = cg_eyes[static_cast<size_t>(side_index)];
      h << "<figure class=eye><details><summary>"
        << (views.photo.empty() ? Img(crop, eye_px, false, alt)
                                : Img(views.photo, eye_px, false, alt))
        << "</summary>" << full << "</details><figcaption>" << caption.str()
        << "</figcaption></figure><figure class=eye data-photo=\"" << Escape(file)
        << "\" data-side=\"" << side << "\">";
      if (views.cg.empty()) {
        h << "<p class=missing>(no CG eye: " << Escape(views.note) << ")</p>";
      } else {
        h << Img(views.cg, eye_px, false, alt + ", CG");
        std::ostringstream tips;
        for (int lid = 0; lid < 2; ++lid) {
          const cv::Point2d d = views.predicted_tip[lid] - views.measured_tip[lid];
          if (!std::isfinite(d.x)) continue;
          // Back to photo pixels, then mm, for the caption.
          const double up_mm = -d.y / views.scale * mm_per_px;
          tips << (lid == 0 ? "upper" : "lower") << " tip: predicted − measured "
               << Num(std::abs(up_mm) < 5e-4 ? 0.0 : up_mm, 3) << " mm up<br>";
        }
        h << "<figcaption>" << tips.str() << "</figcaption>";
      }
      h << "</figure>";
    }
    ++image_index;
  }
  h << "</div>\n";
  for (const JsonView& w : meas_v.Get("warnings").Elements()) warnings.push_back(w.String());

  // Displacements.
  if (meas_v.Has("displacements")) {
    h << "<h2>Displacements (mm, up positive, ± 1σ)</h2>\n<table><tr><th>gaze</th><th "
         "class=l>role</th>";
    for (const char* m : kMuscles) h << "<th>" << m << " dy</th>";
    h << "</tr>\n";
    for (const JsonView& d : meas_v.Get("displacements").Elements()) {
      const double gaze = d.Get("gaze_deg").Number();
      h << "<tr><td>" << Num(gaze, 1) << "°</td><td class=l>" << Escape(d.Get("role").String())
        << "</td>";
      for (const char* m : kMuscles) {
        const JsonView v = d.Get(std::string(m) + "_mm");
        const std::string sigma_key = std::string(m) + "_sigma_mm";
        h << "<td>" << (v.IsNull() ? std::string("—") : Num(v.Numbers(2)[1], 3));
        if (!v.IsNull() && d.Has(sigma_key) && !d.Get(sigma_key).IsNull())
          h << " ± " << Num(d.Get(sigma_key).Numbers(2)[1], 3);
        h << "</td>";
      }
      h << "</tr>\n";
    }
    h << "<tr><td>+15.0°</td><td class=l>thesis Table 4.2</td>";
    for (const char* m : kMuscles) h << "<td>" << Num(kTable42.at(m).first, 1) << "</td>";
    h << "</tr>\n<tr><td>−15.0°</td><td class=l>thesis Table 4.2</td>";
    for (const char* m : kMuscles) h << "<td>" << Num(kTable42.at(m).second, 1) << "</td>";
    h << "</tr></table>\n<p>Table 4.2 is one subject's measurement in the thesis, for reference "
         "only.</p>\n";
  }

  // Rig.
  if (has_rig) {
    const Json rig = Load(out_dir / "rig.json");
    const JsonView rig_v(rig, (out_dir / "rig.json").string());
    // The fit's residuals, dy (what the muscles drive) and dx apart; dy
    // against the displacements' own tolerance (the largest σ_y fitted).
    double ss_dy = 0, ss_dx = 0, sigma_y = 0;
    int n = 0;
    for (const JsonView& res : rig_v.Get("fit").Get("residuals").Elements()) {
      const std::vector<double> v = res.Get("residual_mm").Numbers(2);
      ss_dx += v[0] * v[0];
      ss_dy += v[1] * v[1];
      ++n;
      sigma_y =
          std::max(sigma_y, SigmaYMm(meas, res.Get("source").String(), res.Get("muscle").String()));
    }
    const double rms_dy = n ? std::sqrt(ss_dy / n) : 0, rms_dx = n ? std::sqrt(ss_dx / n) : 0;
    h << "<h2>Rig: k(θ) per muscle</h2>\n<p>Red: fitted k with ±k_sigma; blue: the "
      << Escape(rig_v.Has("interpolation") ? rig_v.Get("interpolation").String() : "linear")
      << " interpolation the deformer uses. Fit residual RMS over "
      << rig_v.Get("fit").Get("observations").Int() << " observations: vertical <b>"
      << Num(rms_dy, 3) << " mm</b> (tolerance " << Num(TolMm(sigma_y), 3) << " mm) "
      << Mark(rms_dy <= TolMm(sigma_y)) << ", horizontal " << Num(rms_dx, 3)
      << " mm (the muscles move a tip along its lid, so dx is only partly fitted; rig.json's "
         "fit block gives residual_dy_rms_mm and residual_dx_rms_mm apart).</p>\n<div class=grid>";
    for (const JsonView& m : rig_v.Get("muscles").Elements()) {
      h << "<figure>" << KPlot(m) << "<figcaption>" << Escape(m.Get("name").String())
        << "</figcaption></figure>";
    }
    h << "</div>\n";
    // Each lid's displacement against the gaze: measured ±σ, the validation
    // photos, and the rig's prediction (k(θ) times the muscle's field at its
    // feature point, along the head's up).
    const fit::Rig rig_model = fit::ParseRig(rig_v);
    h << "<h2>Displacement against gaze per lid</h2>\n<p>Vertical tip displacement (mm, up "
         "positive). Red ●: measured in the photos fitted, ±1σ; orange □: validation photos "
         "(not fitted), ±1σ; blue: the rig's prediction, flat beyond its table (k clamped).</p>"
         "\n<div class=grid>";
    for (const fit::FittedMuscle& m : rig_model.muscles) {
      std::vector<DisplacementPoint> points = {{0.0, 0.0, 0.0, false}};
      if (meas_v.Has("displacements")) {
        for (const JsonView& d : meas_v.Get("displacements").Elements()) {
          const std::string key = m.def.name + "_mm", sigma_key = m.def.name + "_sigma_mm";
          if (!d.Has(key) || d.Get(key).IsNull()) continue;
          DisplacementPoint p;
          p.gaze_deg = d.Get("gaze_deg").Number();
          p.dy_mm = d.Get(key).At(1).Number();
          if (d.Has(sigma_key) && !d.Get(sigma_key).IsNull())
            p.sigma_mm = d.Get(sigma_key).At(1).Number();
          p.validation = d.Has("role") && d.Get("role").String() == "validation";
          points.push_back(p);
        }
      }
      const double dy_per_k =
          rig_model.ImagePlaneMm(fit::MuscleField(m.def.geometry, m.def.feature_point))[1];
      std::vector<std::pair<double, double>> curve;
      for (const fit::TableRow& r : m.table) curve.emplace_back(r.gaze_deg, r.k * dy_per_k);
      h << "<figure>" << DisplacementPlot(points, curve) << "<figcaption>" << Escape(m.def.name)
        << "</figcaption></figure>";
    }
    h << "</div>\n";
    for (const JsonView& w : rig_v.Get("fit").Get("warnings").Elements())
      warnings.push_back(w.String());
  }

  // Validation.
  if (has_val) {
    const Json val = Load(out_dir / "validation.json");
    const JsonView val_v(val, (out_dir / "validation.json").string());
    // The headline is computed from the table below it: vertical (dy, what
    // the muscles drive) and horizontal (dx) apart.
    // Each dy error is marked against its tolerance, TolMm of the measured
    // displacement's σ_y (measurements.json, the comparison's source).
    std::ostringstream rows;
    double ss_dy = 0, ss_dx = 0;
    int n = 0, n_dx = 0, n_within = 0;
    for (const JsonView& c : val_v.Get("comparisons").Elements()) {
      const JsonView me = c.Get("measured_mm");
      const std::vector<double> pr = c.Get("predicted_mm").Numbers(2);
      const double dy = me.At(1).Number();
      ss_dy += (pr[1] - dy) * (pr[1] - dy);
      ++n;
      const double tol = TolMm(SigmaYMm(meas, c.Has("source") ? c.Get("source").String() : "",
                                        c.Get("muscle").String()));
      const bool within = std::abs(pr[1] - dy) <= tol;
      n_within += within;
      rows << "<tr><td>" << Num(c.Get("gaze_deg").Number(), 1) << "°</td><td class=l>"
           << Escape(c.Get("muscle").String()) << "</td><td>" << Num(dy, 3) << "</td><td>"
           << Num(pr[1], 3) << "</td><td>" << Num(pr[1] - dy, 3) << "</td><td>" << Num(tol, 3)
           << "</td><td class=l>" << Mark(within) << "</td>";
      if (me.At(0).IsNull()) {  // no horizontal measurement for this lid
        rows << "<td>-</td><td>" << Num(pr[0], 3) << "</td><td>-</td></tr>\n";
      } else {
        const double dx = me.At(0).Number();
        ss_dx += (pr[0] - dx) * (pr[0] - dx);
        ++n_dx;
        rows << "<td>" << Num(dx, 3) << "</td><td>" << Num(pr[0], 3) << "</td><td>"
             << Num(pr[0] - dx, 3) << "</td></tr>\n";
      }
      if (c.Has("clamped") && c.Get("clamped").Bool())
        warnings.push_back("validation at " + Num(c.Get("gaze_deg").Number(), 1) + "° (" +
                           c.Get("muscle").String() + "): outside the fitted angles, k clamped");
    }
    h << "<h2>Validation (photos not used for fitting)</h2>\n<p>RMS error over the " << n
      << " comparisons below: vertical <b>" << Num(n ? std::sqrt(ss_dy / n) : 0.0, 3)
      << " mm</b>, horizontal " << (n_dx ? Num(std::sqrt(ss_dx / n_dx), 3) + " mm" : "-")
      << " (the two together, validation.json's rms_error_mm: "
      << Num(val_v.Get("rms_error_mm").Number(), 3) << " mm). " << n_within << " of " << n
      << " dy errors within their tolerance " << Mark(n_within == n)
      << ": twice the measured displacement's 1σ and the measure stage's accuracy on rendered "
         "truth ("
      << Num(kMeasureAccuracyMm, 2) << " mm) added in quadrature.</p>\n<table><tr><th>gaze</th>"
      << "<th class=l>muscle</th><th>measured dy</th><th>predicted dy</th><th>dy error mm</th>"
      << "<th>tolerance mm</th><th class=l>dy</th>"
      << "<th>measured dx</th><th>predicted dx</th><th>dx error mm</th></tr>\n"
      << rows.str();
    h << "</table>\n";
  }

  h << "<h2>Warnings</h2>\n";
  if (warnings.empty()) {
    h << "<p class=ok>None.</p>\n";
  } else {
    h << "<ul>";
    for (const std::string& w : warnings) h << "<li class=warn>" << Escape(w) << "</li>";
    h << "</ul>\n";
  }
  // Provenance: the inputs every stage read, by SHA-256 (each JSON file here
  // carries its own, with the options used).
  h << "<h2>Provenance</h2>\n<p>lidcal "
    << Escape(cal_v.Get("provenance").Get("tool_version").String())
    << ". Inputs (SHA-256):</p>\n<table><tr><th class=l>file</th><th class=l>sha256</th></tr>\n";
  std::map<std::string, std::string> inputs;
  for (const Json* doc : {&cal, &meas}) {
    if (doc->contains("provenance") && (*doc)["provenance"].contains("inputs_sha256")) {
      for (const auto& [name, sha] : (*doc)["provenance"]["inputs_sha256"].items())
        if (sha.is_string()) inputs[name] = sha.get<std::string>();
    }
  }
  for (const auto& [name, sha] : inputs)
    h << "<tr><td class=l>" << Escape(name) << "</td><td class=l><code>" << Escape(sha)
      << "</code></td></tr>\n";
  h << "</table>\n</body></html>\n";
  return h.str();
}

}  // namespace lidcal::cli

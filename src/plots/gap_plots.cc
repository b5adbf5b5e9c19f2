#include "ste/plots/gap_plots.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "ste/units.h"

namespace ste::gap {
namespace {

using internal::EnhancedLiteral;
using internal::Fmt;
using internal::GpString;

constexpr double kBandFt = 500.0;
constexpr int kMaxWhereBars = 15;
constexpr int kMaxPoints = 6000;
const char* const kBefore = "#d62728";
const char* const kAfter = "#1f77b4";
const char* const kReference = "#555555";

// "dir/A320_abc_climb.csv" -> "A320_abc_climb"
std::string ShortName(const std::string& file) {
  std::string s = file.substr(file.find_last_of('/') == std::string::npos ? 0 : file.find_last_of('/') + 1);
  if (s.size() > 4 && s.compare(s.size() - 4, 4, ".csv") == 0) s.resize(s.size() - 4);
  return s;
}

// Mean misfit per step in altitude bands: "band_centre_ft mean steps" lines.
std::string BandMeans(const std::vector<StepMisfit>& steps, double* max_mean) {
  std::map<int, std::pair<double, int>> bands;
  for (const StepMisfit& s : steps) {
    const int b = static_cast<int>(std::floor(s.altitude_m / units::kFoot_m / kBandFt));
    bands[b].first += s.total();
    ++bands[b].second;
  }
  std::ostringstream out;
  for (const auto& [b, v] : bands) {
    if (v.second < 3) continue;  // a band with a couple of steps says nothing
    const double mean = v.first / v.second;
    *max_mean = std::max(*max_mean, mean);
    out << Fmt("%.1f", (b + 0.5) * kBandFt) << '\t' << Fmt("%.6g", mean) << '\t' << v.second << '\n';
  }
  return out.str();
}

std::string Header(const GapReport& r) {
  return EnhancedLiteral(r.typecode) + ", " + std::to_string(r.flights) + (r.flights == 1 ? " flight" : " flights") +
         ", " + std::to_string(r.steps) + " steps";
}

std::string VerdictText(const GapReport& r) {
  std::string v;
  for (const auto& e : r.verdict) v += (v.empty() ? "" : "+") + e;
  return v;
}

void PlotMisfitAltitude(internal::Gnuplot& gp, const GapReport& r) {
  if (r.steps_before.empty()) return gp.Fail("misfit_altitude.png: no steps");
  double top = 0;
  const std::string before = gp.Data("before.dat", BandMeans(r.steps_before, &top));
  const bool have_after = !r.chosen.empty();
  const std::string after = have_after ? gp.Data("after.dat", BandMeans(r.steps_after, &top)) : "";
  const std::string ref = r.steps_reference.empty() ? "" : gp.Data("ref.dat", BandMeans(r.steps_reference, &top));
  std::ostringstream pts;
  const int stride = std::max<int>(1, static_cast<int>(r.steps_before.size()) / kMaxPoints + 1);
  double lo = INFINITY, h_lo = INFINITY, h_hi = -INFINITY;
  for (const StepMisfit& s : r.steps_before) {
    h_lo = std::min(h_lo, s.altitude_m / units::kFoot_m);
    h_hi = std::max(h_hi, s.altitude_m / units::kFoot_m);
  }
  for (size_t i = 0; i < r.steps_before.size(); i += stride) {
    const StepMisfit& s = r.steps_before[i];
    const double v = std::max(s.total(), 1e-3);
    lo = std::min(lo, v);
    pts << Fmt("%.6g", v) << '\t' << Fmt("%.1f", s.altitude_m / units::kFoot_m) << '\n';
  }
  const std::string points = gp.Data("points.dat", pts.str());
  std::ostringstream s;
  s << "set datafile separator '\\t'\n";
  s << "set title " << GpString(Header(r) + ": misfit per step along the climb\n{/*0.85 gap " +
                                Fmt("%.2f", r.gap_before) + " ± " + Fmt("%.2f", r.gap_se) + " per step; verdict " +
                                VerdictText(r) + ", shrink " + Fmt("%.0f", 100 * r.shrink) + " %}")
    << "\n";
  s << "set xlabel 'misfit per step (sum of squared whitened residuals), log scale'\n";
  s << "set ylabel 'pressure altitude [ft]'\nset logscale x\n";
  s << "set xrange [" << Fmt("%.3g", std::max(1e-3, lo * 0.8)) << ":*]\n";
  s << "set yrange [" << Fmt("%.0f", std::floor(h_lo / kBandFt) * kBandFt) << ":"
    << Fmt("%.0f", std::ceil(h_hi / kBandFt) * kBandFt) << "]\n";
  s << "set key top right font ',12' samplen 2 opaque box lc rgb '#bbbbbb' noenhanced\n";
  s << "plot " << GpString(points) << " using 1:2 with points pt 7 ps 0.35 lc rgb '#f4b6b6' title 'data, each step (base model)'";
  s << ", " << GpString(before) << " using 2:1 with linespoints lw 2.5 pt 7 ps 1 lc rgb '" << kBefore
    << "' title 'data, base model (500 ft bands)'";
  if (have_after)
    s << ", " << GpString(after) << " using 2:1 with linespoints lw 2.5 pt 5 ps 1 lc rgb '" << kAfter
      << "' title " << GpString("data, with " + VerdictText(r));
  if (!ref.empty())
    s << ", " << GpString(ref) << " using 2:1 with linespoints lw 2.5 dt 2 pt 9 ps 1 lc rgb '" << kReference
      << "' title 'simulated reference'";
  s << "\n";
  gp.Run("misfit_altitude.png", 1100, 850, s.str());
}

void PlotWhere(internal::Gnuplot& gp, const GapReport& r) {
  if (r.where.empty()) return;  // no excess: nothing to rank (the report says so)
  std::ostringstream d;
  const int n = std::min<int>(kMaxWhereBars, static_cast<int>(r.where.size()));
  // Most concentrated at the top: row 0 is drawn at y = n - 1.
  for (int i = 0; i < n; ++i) {
    const WhereEntry& w = r.where[i];
    const std::string range = w.dimension == "flight" ? ShortName(w.range) : w.range;
    d << w.dimension + ": " + range << '\t' << Fmt("%.4f", 100 * w.share) << '\t'
      << Fmt("%.4f", 100 * w.step_share) << '\t' << (n - 1 - i) << '\n';
  }
  const std::string file = gp.Data("where.dat", d.str());
  std::ostringstream s;
  s << "set datafile separator '\\t'\n";
  s << "set title " << GpString(Header(r) + ": where the gap lies\n{/*0.85 the " + std::to_string(n) +
                                " most concentrated groups (share of the gap less share of the steps), top first}")
    << "\n";
  s << "set xlabel 'share [%]'\nset yrange [-0.7:" << n - 0.3 << "]\nset xrange [0:*]\nset grid x\nunset grid\nset grid x\n";
  s << "set ytics scale 0 font ',11' noenhanced\nset key bottom right font ',12' opaque box\n";
  s << "plot " << GpString(file) << " using ($2/2):4:(0):2:($4-0.38):($4+0.02):ytic(1) with boxxyerror fs solid 0.8 "
    << "noborder lc rgb '" << kBefore << "' title 'share of the gap', "
    << GpString(file) << " using ($3/2):4:(0):3:($4-0.02):($4+0.3) with boxxyerror fs solid 0.8 noborder lc rgb '"
    << kReference << "' title 'share of the steps'\n";
  gp.Run("where.png", 1200, std::max(500, 120 + 48 * n), s.str());
}

// [lo, hi] covering 0, the threshold and the bars (value -+ err), with a margin.
std::string Range(double lo, double hi, double threshold) {
  lo = std::min({lo, 0.0, threshold});
  hi = std::max({hi, 0.0, threshold});
  const double pad = 0.08 * std::max(hi - lo, 1e-9);
  return "[" + Fmt("%.6g", lo - pad) + ":" + Fmt("%.6g", hi + pad) + "]";
}

void PlotCandidates(internal::Gnuplot& gp, const GapReport& r) {
  if (r.candidates.empty()) return;
  std::ostringstream d;
  const int n = static_cast<int>(r.candidates.size());
  bool any_cv = false;
  double s_lo = 0, s_hi = 0, g_lo = 0, g_hi = 0;
  for (int i = 0; i < n; ++i) {
    const Candidate& c = r.candidates[i];
    const bool chosen = c.effects.size() == 1 && Contains(r.chosen, c.effects.front());
    const std::string label = c.effect + (c.applicable ? "" : " (n/a)") + (chosen ? " ✔" : "");
    const double score = c.applicable && c.cross_validated && std::isfinite(c.score) ? c.score : 0.0;
    const double gain = c.applicable && std::isfinite(c.cv_gain) ? c.cv_gain : 0.0;
    const double se = c.applicable && c.cross_validated && std::isfinite(c.cv_gain_se) ? c.cv_gain_se : 0.0;
    any_cv = any_cv || c.cross_validated;
    s_lo = std::min(s_lo, score);
    s_hi = std::max(s_hi, score);
    g_lo = std::min(g_lo, gain - se);
    g_hi = std::max(g_hi, gain + se);
    d << label << '\t' << Fmt("%.5g", score) << '\t' << Fmt("%.5g", gain) << '\t' << Fmt("%.5g", se) << '\t'
      << (n - 1 - i) << '\t' << (chosen ? 1 : 0) << '\n';
  }
  const std::string file = gp.Data("candidates.dat", d.str());
  const std::string y_lo = "-0.7", y_hi = std::to_string(n) + "-0.3";
  auto vline = [&](int id, double x, const char* style) {
    return "set arrow " + std::to_string(id) + " from " + Fmt("%.6g", x) + "," + y_lo + " to " + Fmt("%.6g", x) + "," +
           y_hi + " nohead front " + style + "\n";
  };
  const std::string colour = "($6 > 0 ? 0x2ca02c : 0x1f77b4)";
  std::ostringstream s;
  s << "set datafile separator '\\t'\n";
  const std::string title = Header(r) + ": candidate effects (verdict " + VerdictText(r) + "; ✔ chosen, green)";
  if (any_cv)
    s << "set multiplot layout 1,2 title " << GpString(title) << " font ',15'\n";
  s << "set yrange [" << y_lo << ":" << y_hi << "]\nset ytics scale 0 font ',12' noenhanced\nunset grid\nset grid x\n";
  s << "set key bottom right font ',11' opaque box\nset style fill solid 0.8 noborder\n";
  // Left: score (cross-validated gain / its se); with fewer than 3 flights there is none.
  if (any_cv) {
    s << "set title 'cross-validated score (gain / se)'\nset xrange " << Range(s_lo, s_hi, r.score_threshold) << "\n";
    s << vline(1, 0, "lw 1 lc rgb '#000000'") << vline(2, r.score_threshold, "dt 2 lw 2 lc rgb '#d62728'");
    s << "plot " << GpString(file) << " using ($2/2):5:($2 < 0 ? $2 : 0):($2 < 0 ? 0 : $2):($5-0.35):($5+0.35):"
      << colour << ":ytic(1) with boxxyerror lc rgb variable notitle, "
      << "NaN with lines dt 2 lw 2 lc rgb '#d62728' title " << GpString("threshold " + Fmt("%.2f", r.score_threshold))
      << "\n";
  }
  s << "unset arrow\n";
  // Right: gain per step with its se.
  s << "set title " << GpString(any_cv ? "held-out gain in misfit per step (± se)"
                                       : title + "\n{/*0.8 fewer than 3 flights: in-sample gain per step less a BIC penalty, no score}")
    << "\n";
  s << "set xrange " << Range(g_lo, g_hi, r.gain_threshold) << "\n";
  s << vline(3, 0, "lw 1 lc rgb '#000000'") << vline(4, r.gain_threshold, "dt 2 lw 2 lc rgb '#d62728'");
  if (any_cv) s << "set format y ''\n";
  s << "plot " << GpString(file) << " using ($3/2):5:($3 < 0 ? $3 : 0):($3 < 0 ? 0 : $3):($5-0.35):($5+0.35):" << colour
    << (any_cv ? "" : ":ytic(1)") << " with boxxyerror lc rgb variable notitle, "
    << GpString(file) << " using 3:5:($3-$4):($3+$4) with xerrorbars pt 0 lw 1.5 lc rgb '#222222' notitle, "
    << "NaN with lines dt 2 lw 2 lc rgb '#d62728' title " << GpString("threshold " + Fmt("%.3g", r.gain_threshold))
    << "\n";
  if (any_cv) s << "unset multiplot\n";
  gp.Run("candidates.png", any_cv ? 1400 : 950, std::max(500, 160 + 55 * n), s.str());
}

}  // namespace

internal::PlotResult WriteGapPlots(const GapReport& r, const std::string& dir) {
  internal::PlotResult result;
  internal::Gnuplot gp;
  if (!gp.Open(dir, &result)) return result;
  PlotMisfitAltitude(gp, r);
  PlotWhere(gp, r);
  PlotCandidates(gp, r);
  gp.Finish();
  return result;
}

}  // namespace ste::gap

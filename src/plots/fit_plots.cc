#include "ste/plots/fit_plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "ste/plots/gnuplot.h"
#include "ste/physics/drag_polar.h"

namespace ste::fit {
namespace {

using internal::Colour;
using internal::EnhancedLiteral;
using internal::Fmt;
using internal::GpString;
using internal::kNumColours;
using Plotter = internal::Gnuplot;

constexpr int kMaxScatterPoints = 4000;
constexpr int kMaxLegendEntries = 12;  // more flights or chains: one unlabelled colour each
constexpr int kGridPoints = 200;
constexpr double kKgPerTonne = 1000.0;
// ---- numerics ----

double Quantile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = p * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

double StdDev(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  double m = 0;
  for (double x : v) m += x;
  m /= v.size();
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

// Silverman's rule of thumb; a small positive width for (near-)constant samples.
double Bandwidth(const std::vector<double>& v) {
  const double sd = StdDev(v);
  const double iqr = Quantile(v, 0.75) - Quantile(v, 0.25);
  double spread = sd;
  if (iqr > 0) spread = std::min(sd, iqr / 1.34);
  if (!(spread > 0)) spread = std::max(std::fabs(v.empty() ? 1.0 : v[0]) * 1e-6, 1e-12);
  return 0.9 * spread * std::pow(static_cast<double>(std::max<size_t>(v.size(), 1)), -0.2);
}

// Gaussian kernel density of `v` at `x`, reflected at the support bounds [a, b]
// (infinite: none) so that no density leaks past a bound the draws respect.
double Kde(const std::vector<double>& v, double h, double x, double a = -INFINITY, double b = INFINITY) {
  if (v.empty()) return 0;
  auto k = [h](double z) {
    z /= h;
    return std::exp(-0.5 * z * z);
  };
  double s = 0;
  for (double xi : v) {
    s += k(x - xi);
    if (std::isfinite(a)) s += k(x - (2 * a - xi));
    if (std::isfinite(b)) s += k(x - (2 * b - xi));
  }
  return s / (v.size() * h * std::sqrt(2 * M_PI));
}

// Kernel density of `v` on a grid, as "x y" lines; the grid spans the draws
// +- 3 bandwidths, cut at the bounds. A bound the draws do not respect is ignored.
std::string KdeTable(const std::vector<double>& v, double a, double b, double* grid_lo, double* grid_hi,
                     double* peak = nullptr) {
  std::ostringstream out;
  if (v.empty()) return "";
  const double h = Bandwidth(v);
  const double vmin = *std::min_element(v.begin(), v.end()), vmax = *std::max_element(v.begin(), v.end());
  if (vmin < a) a = -INFINITY;
  if (vmax > b) b = INFINITY;
  const double lo = std::max(vmin - 3 * h, a), hi = std::min(vmax + 3 * h, b);
  for (int g = 0; g < kGridPoints; ++g) {
    const double x = lo + (hi - lo) * g / (kGridPoints - 1);
    const double y = Kde(v, h, x, a, b);
    if (peak) *peak = std::max(*peak, y);
    out << Fmt("%.9g", x) << ' ' << Fmt("%.9g", y) << '\n';
  }
  *grid_lo = std::min(*grid_lo, lo);
  *grid_hi = std::max(*grid_hi, hi);
  return out.str();
}

double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// ---- what the plots show ----

struct FitData {
  std::vector<std::vector<model::StepRecord>> steps;  // per flight, at the MAP point
  int num_flights = 0;
  std::string header;  // "B744 (Boeing 747-400), model kinematic, 10 flights"
  std::string chains_note;  // ", 4 chains x 2000 draws" or ", MAP + Laplace"
  // Whole flights: the series are phase segments, named in legends by their
  // phase; series_words is the gnuplot assignment of their names (one word each).
  bool segments = false;
  std::string series_words;
  // The legend title of series f+1 inside a gnuplot `for [f=...]`.
  std::string SeriesTitle() const {
    return segments ? "title sprintf('%d: %s', f+1, word(series, f+1))" : "title sprintf('flight %d', f+1)";
  }
};

FitData Collect(const TypeFit& fit, const Posterior* post) {
  FitData d;
  d.num_flights = static_cast<int>(fit.model.flights.size());
  for (int f = 0; f < d.num_flights; ++f) d.steps.push_back(fit.model.Steps(fit.map.x.data(), f));
  std::string name = fit.aircraft.name.empty() ? "" : " (" + fit.aircraft.name + ")";
  // Whole flights: the series are phase segments, several to one flight (one file).
  std::set<std::string> keys;
  for (const auto& f : fit.model.flights) keys.insert(f.flight_key.empty() ? f.file : f.flight_key);
  const int n_flights = static_cast<int>(keys.size());
  d.header = EnhancedLiteral(fit.typecode + name) + ", model " + model::ToString(fit.model.options.kind) + ", " +
             std::to_string(n_flights) + (n_flights == 1 ? " flight" : " flights") +
             (n_flights < d.num_flights ? " in " + std::to_string(d.num_flights) + " phase segments" : "");
  d.segments = std::any_of(fit.model.flights.begin(), fit.model.flights.end(), [](const trajectory::FlightSeries& f) {
    return f.phase != trajectory::FlightPhase::kClimb;
  });
  std::string words;
  for (const auto& f : fit.model.flights) words += (words.empty() ? "" : " ") + std::string(trajectory::ToString(f.phase));
  d.series_words = "series = " + GpString(words) + "\n";
  if (post && post->draws_per_chain > 0)
    d.chains_note = ", " + std::to_string(post->values.size()) + " chains × " +
                    std::to_string(post->draws_per_chain) + " draws";
  else
    d.chains_note = ", MAP + Laplace";
  return d;
}

// A pooled column of the posterior, every chain's complete draws, thinned to at most max_points.
std::vector<double> Pooled(const Posterior& p, int col, int max_points = 0) {
  std::vector<double> v;
  const int n = p.draws_per_chain, nc = static_cast<int>(p.values.size());
  const int total = n * nc;
  const int stride = max_points > 0 && total > max_points ? (total + max_points - 1) / max_points : 1;
  int i = 0;
  for (int c = 0; c < nc; ++c)
    for (int r = 0; r < n; ++r, ++i)
      if (i % stride == 0) v.push_back(p.values[c](r, col));
  return v;
}

std::string ColourWords(int n) {
  std::string w;
  for (int i = 0; i < n; ++i) w += std::string(i ? " " : "") + Colour(i);
  return GpString(w);
}

// 1. Traces (right) and kernel densities (left) per chain of C_D0, e, k: the paper's Fig. 4.
void PlotTraceDensity(Plotter& pl, const TypeFit& fit, const Posterior& p, const FitData& d) {
  const int nc = static_cast<int>(p.values.size()), n = p.draws_per_chain;
  const char* names[3] = {"C_{D0}", "e", "k"};
  const double map_values[3] = {fit.map.cd0, fit.map.e, fit.map.k};
  std::ostringstream trace;
  for (int c = 0; c < nc; ++c) {
    for (int r = 0; r < n; ++r)
      trace << r + 1 << ' ' << Fmt("%.9g", p.values[c](r, 0)) << ' ' << Fmt("%.9g", p.values[c](r, 1)) << ' '
            << Fmt("%.9g", p.values[c](r, 2)) << '\n';
    trace << "\n\n";
  }
  const std::string trace_file = pl.Data("trace.dat", trace.str());
  std::ostringstream s;
  s << "colours = " << ColourWords(nc) << "\n";
  s << "set multiplot layout 3,2 columnsfirst title " << GpString(d.header + d.chains_note + ": posterior by chain")
    << " font ',15'\n";
  s << "set key top right font ',11' opaque box lc rgb '#bbbbbb' samplen 2\n";
  std::ostringstream right;
  for (int j = 0; j < 3; ++j) {
    // Densities: one block per chain, reflected at the parameter's bounds.
    const double a = j == 0 ? 0.0 : j == 1 ? fit.model.options.e_min : physics::InducedDragFactor(fit.model.options.e_max, fit.aircraft.aspect_ratio);
    const double b = j == 0 ? INFINITY : j == 1 ? fit.model.options.e_max : physics::InducedDragFactor(fit.model.options.e_min, fit.aircraft.aspect_ratio);
    double lo = INFINITY, hi = -INFINITY;
    std::ostringstream kde;
    for (int c = 0; c < nc; ++c) {
      std::vector<double> v;
      for (int r = 0; r < n; ++r) v.push_back(p.values[c](r, j));
      kde << KdeTable(v, a, b, &lo, &hi) << "\n\n";
    }
    if (std::isfinite(map_values[j])) lo = std::min(lo, map_values[j]), hi = std::max(hi, map_values[j]);
    if (j == 1) lo = std::min(lo, a), hi = std::max(hi, b);  // show the whole uniform prior of e
    const double xpad = 0.03 * (hi - lo > 0 ? hi - lo : std::fabs(hi) + 1e-9);
    const std::string kde_file = pl.Data("kde_" + std::to_string(j) + ".dat", kde.str());
    const std::string label = std::string(names[j]) + " [-]";
    s << "set xlabel " << GpString(label) << "\nset ylabel 'density'\nset format x '%g'\nset xrange ["
      << Fmt("%.9g", lo - xpad) << ":" << Fmt("%.9g", hi + xpad) << "]\nset yrange [0:*]\n";
    s << "unset arrow\n";
    if (std::isfinite(map_values[j]))
      s << "set arrow from " << Fmt("%.9g", map_values[j]) << ", graph 0 to " << Fmt("%.9g", map_values[j])
        << ", graph 1 nohead dt 2 lc rgb 'black' lw 1.5\n";
    if (j == 1) {  // the uniform prior's bounds of e, when in view
      for (double bound : {a, b})
        s << "set arrow from " << bound << ", graph 0 to " << bound << ", graph 1 nohead dt 3 lc rgb '#888888' lw 2\n";
    }
    s << (j <= 1 ? "set key\n" : "unset key\n");
    s << "plot for [c=0:" << nc - 1 << "] " << GpString(kde_file)
      << " index c using 1:2 with lines lw 2 lc rgb word(colours, c+1) "
      << (nc <= kMaxLegendEntries && j == 0 ? "title sprintf('chain %d', c+1)" : "notitle")
      << (j == 0 ? ", NaN with lines dt 2 lc rgb 'black' lw 1.5 title 'MAP'"
                 : ", NaN with lines dt 3 lc rgb '#888888' lw 2 title 'prior bounds'")
      << "\n";
    right << "set xlabel 'draw (after warm-up)'\nset ylabel " << GpString(label) << "\nunset arrow\nunset key\n"
          << "set yrange [*:*]\n"
          << "set xrange [1:" << std::max(n, 2) << "]\n"
          << "plot for [c=0:" << nc - 1 << "] " << GpString(trace_file) << " index c using 1:" << j + 2
          << " with lines lw 0.8 lc rgb word(colours, c+1) notitle\n";
  }
  s << right.str() << "unset multiplot\n";
  pl.Run("trace_density.png", 1400, 1000, s.str());
}

// 2. Joint posterior of (C_D0, k), thinned, MAP marked: the paper's Fig. 5.
void PlotJoint(Plotter& pl, const TypeFit& fit, const Posterior& p, const FitData& d) {
  const int nc = static_cast<int>(p.values.size()), n = p.draws_per_chain;
  const int total = n * nc;
  const int stride = total > kMaxScatterPoints ? (total + kMaxScatterPoints - 1) / kMaxScatterPoints : 1;
  std::ostringstream pts;
  int i = 0, shown = 0;
  for (int c = 0; c < nc; ++c) {
    for (int r = 0; r < n; ++r, ++i)
      if (i % stride == 0) {
        pts << Fmt("%.9g", p.values[c](r, 0)) << ' ' << Fmt("%.9g", p.values[c](r, 2)) << '\n';
        ++shown;
      }
    pts << "\n\n";
  }
  const std::string file = pl.Data("joint.dat", pts.str());
  const std::vector<double> cd0 = Pooled(p, 0), k = Pooled(p, 2);
  double corr = NAN;
  if (cd0.size() > 2) {
    double mx = 0, my = 0;
    for (size_t j = 0; j < cd0.size(); ++j) mx += cd0[j], my += k[j];
    mx /= cd0.size(), my /= cd0.size();
    double sxy = 0, sxx = 0, syy = 0;
    for (size_t j = 0; j < cd0.size(); ++j)
      sxy += (cd0[j] - mx) * (k[j] - my), sxx += (cd0[j] - mx) * (cd0[j] - mx), syy += (k[j] - my) * (k[j] - my);
    corr = sxy / std::sqrt(sxx * syy);
  }
  std::ostringstream s;
  s << "colours = " << ColourWords(nc) << "\n";
  s << "set title " << GpString(d.header + d.chains_note + "\njoint posterior of C_{D0} and k (" +
                                std::to_string(shown) + " draws shown, correlation " + Fmt("%.2f", corr) + ")")
    << "\n";
  s << "set xlabel 'C_{D0} [-]'\nset ylabel 'k = 1/(π A e) [-]'\nset format x '%g'\nset format y '%g'\n";
  s << "set key outside right top vertical font ',12' samplen 1\nset offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n";
  const std::string alpha = pl.cairo() ? "#80" : "#";
  s << "plot for [c=0:" << nc - 1 << "] " << GpString(file)
    << " index c using 1:2 with points pt 7 ps 0.6 lc rgb ('" << alpha << "'.word(colours, c+1)[2:7]) "
    << (nc <= kMaxLegendEntries ? "title sprintf('chain %d', c+1)" : "notitle");
  if (std::isfinite(fit.map.cd0) && std::isfinite(fit.map.k))
    s << ", '-' using 1:2 with points pt 2 ps 3.5 lw 3 lc rgb 'black' title sprintf('MAP (%.4f, %.4f)', "
      << Fmt("%.9g", fit.map.cd0) << ", " << Fmt("%.9g", fit.map.k) << ")";
  s << ", '-' using 1:2 with points pt 6 ps 3 lw 2.5 lc rgb '#e0a000' title 'posterior mean'\n";
  if (std::isfinite(fit.map.cd0) && std::isfinite(fit.map.k))
    s << Fmt("%.9g", fit.map.cd0) << ' ' << Fmt("%.9g", fit.map.k) << "\ne\n";
  s << Fmt("%.9g", p.cd0.mean) << ' ' << Fmt("%.9g", p.k.mean) << "\ne\n";
  pl.Run("joint_cd0_k.png", 1200, 900, s.str());
}

// 3. Per-flight masses within the prior range, and per-step mass bands over time: the paper's Figs 8-9.
void PlotMass(Plotter& pl, const TypeFit& fit, const Posterior* p, const FitData& d) {
  const aircraft::MassPrior mp = fit.aircraft.mass_prior();
  const double lo_t = mp.lower_kg / kKgPerTonne, hi_t = mp.upper_kg / kKgPerTonne;
  const double pad = 0.06 * (hi_t - lo_t);
  const int nf = d.num_flights;
  const bool have_draws = p && p->draws_per_chain >= 4;
  const bool step_panel = have_draws && !p->step_mass.empty();
  std::ostringstream s;
  s << "colours = " << ColourWords(nf) << "\n" << d.series_words;
  if (step_panel)
    s << "set multiplot layout 2,1 title " << GpString(d.header + d.chains_note + ": mass") << " font ',15'\n";
  const std::string prior_label = "prior range [OEW, MTOW] = [" + Fmt("%.0f", lo_t) + ", " + Fmt("%.0f", hi_t) + "] t";
  if (have_draws) {
    // Densities per flight [1/t] on the prior range, with the truncated-normal prior.
    std::ostringstream kde;
    double peak = 0;
    for (int f = 0; f < nf; ++f) {
      std::vector<double> v = Pooled(*p, 3 + f);
      for (double& x : v) x /= kKgPerTonne;
      double glo = INFINITY, ghi = -INFINITY;
      kde << KdeTable(v, lo_t, hi_t, &glo, &ghi, &peak) << "\n\n";
    }
    const std::string kde_file = pl.Data("mass_kde.dat", kde.str());
    std::ostringstream prior;
    const double mu = mp.mean_kg / kKgPerTonne, sd = mp.sd_kg / kKgPerTonne;
    const double z = NormalCdf((hi_t - mu) / sd) - NormalCdf((lo_t - mu) / sd);
    for (int g = 0; g < kGridPoints; ++g) {
      const double x = lo_t + (hi_t - lo_t) * g / (kGridPoints - 1);
      const double u = (x - mu) / sd;
      prior << Fmt("%.9g", x) << ' ' << Fmt("%.9g", std::exp(-0.5 * u * u) / (sd * std::sqrt(2 * M_PI) * z)) << '\n';
    }
    const std::string prior_file = pl.Data("mass_prior.dat", prior.str());
    if (!step_panel) s << "set title " << GpString(d.header + d.chains_note + "\nposterior of the mean mass per " +
                                                 (d.segments ? "phase segment" : "flight")) << "\n";
    else s << "set title 'posterior of the mean mass per flight' font ',13'\n";
    s << "set object 1 rect from " << lo_t << ", graph 0 to " << hi_t << ", graph 1 behind fc rgb '#eef3fa' fs solid 1.0 noborder\n";
    s << "set xrange [" << lo_t - pad << ":" << hi_t + pad << "]\nset yrange [0:" << Fmt("%.6g", peak * (nf > 4 ? 1.6 : 1.4)) << "]\n";
    s << "set xlabel 'mass m [t]'\nset ylabel 'density [1/t]'\nset format y '%g'\n";
    s << "set key inside top center horizontal opaque box lc rgb '#bbbbbb' font ',11' samplen 2 maxrows 3\n";
    for (int f = 0; f < nf && nf <= kMaxLegendEntries; ++f)
      if (std::isfinite(fit.map.flight_mass_kg[f]))
        s << "set arrow from " << Fmt("%.6g", fit.map.flight_mass_kg[f] / kKgPerTonne) << ", graph 0 to "
          << Fmt("%.6g", fit.map.flight_mass_kg[f] / kKgPerTonne) << ", graph 0.85 nohead dt 3 lw 2 lc rgb '"
          << Colour(f) << "'\n";
    for (double b : {lo_t, hi_t})
      s << "set arrow from " << b << ", graph 0 to " << b << ", graph 1 nohead dt 2 lc rgb '#4a6fa5' lw 2\n";
    s << "set label 1 'OEW' at " << lo_t << ", graph 0.05 right offset -0.5,0 tc rgb '#4a6fa5'\n";
    s << "set label 2 'MTOW' at " << hi_t << ", graph 0.05 left offset 0.5,0 tc rgb '#4a6fa5'\n";
    s << "plot " << GpString(prior_file) << " using 1:2 with lines dt 2 lw 2 lc rgb '#777777' title "
      << GpString(d.segments ? "prior of a flight's first segment (truncated normal; later ones are tied to it)"
                             : "prior (truncated normal)")
      << ", for [f=0:" << nf - 1 << "] " << GpString(kde_file)
      << " index f using 1:2 with lines lw 2.2 lc rgb word(colours, f+1) "
      << (nf <= kMaxLegendEntries ? d.SeriesTitle() : "notitle")
      << (nf <= kMaxLegendEntries ? ", NaN with lines dt 3 lw 2 lc rgb '#444444' title 'MAP (dotted)'" : "") << "\n";
  } else {
    // MAP +- Laplace 90 % interval per flight.
    std::ostringstream pts;
    const auto& sd = fit.map.laplace.flight_mass_sd_kg;
    for (int f = 0; f < nf; ++f) {
      const double m = fit.map.flight_mass_kg[f] / kKgPerTonne;
      const double s_t = f < static_cast<int>(sd.size()) && std::isfinite(sd[f]) ? sd[f] / kKgPerTonne : 0.0;
      pts << Fmt("%.9g", m) << ' ' << f + 1 << ' ' << Fmt("%.9g", m - 1.645 * s_t) << ' '
          << Fmt("%.9g", m + 1.645 * s_t) << '\n';
    }
    const std::string file = pl.Data("mass_map.dat", pts.str());
    s << "set title " << GpString(d.header + d.chains_note + "\nMAP mass per " + (d.segments ? "phase segment" : "flight") +
                                   " with Laplace 90 % interval") << "\n";
    s << "set object 1 rect from " << lo_t << ", graph 0 to " << hi_t << ", graph 1 behind fc rgb '#eef3fa' fs solid 1.0 noborder\n";
    s << "set xrange [" << lo_t - pad << ":" << hi_t + pad << "]\nset yrange [0.3:" << nf + 0.7 << "]\n";
    s << "set ytics 1\nset xlabel 'mass m [t]'\nset ylabel " << (d.segments ? "'phase segment'" : "'flight'")
      << "\nset key top right opaque box font ',11'\n";
    if (d.segments && nf <= kMaxLegendEntries)  // each segment's row named by its phase
      for (int f = 0; f < nf; ++f)
        s << "set ytics add (sprintf('%d: %s', " << f + 1 << ", word(series, " << f + 1 << ")) " << f + 1 << ")\n";
    s << "set label 1 " << GpString(prior_label) << " at graph 0.02, graph 0.96 tc rgb '#4a6fa5'\n";
    s << "plot " << GpString(file) << " using 1:2:3:4 with xerrorbars pt 7 ps 1.5 lw 2 lc rgb '#1f77b4' title 'MAP ± 1.645 sd'\n";
  }
  if (step_panel) {
    // Per-step masses: median and 5-95 % band over time, per flight.
    std::ostringstream band;
    size_t j = 0;
    const int offset = fit.model.options.kind == model::ModelKind::kKinematic ? 1 : 0;
    for (int f = 0; f < nf; ++f) {
      const auto& steps = d.steps[f];
      const double t0 = steps.empty() ? 0 : steps.front().time_s;
      const size_t ns = fit.model.layout[f].step_mass_blocks.size();
      for (size_t t = 0; t < ns && j < p->step_mass.size(); ++t, ++j) {
        const size_t st = std::min(t + offset, steps.size() - 1);
        const auto& sm = p->step_mass[j];
        band << Fmt("%.3f", steps[st].time_s - t0) << ' ' << Fmt("%.6g", sm.q05 / kKgPerTonne) << ' '
             << Fmt("%.6g", sm.q50 / kKgPerTonne) << ' ' << Fmt("%.6g", sm.q95 / kKgPerTonne) << ' '
             << Fmt("%.6g", steps[st].mass_kg / kKgPerTonne) << '\n';
      }
      band << "\n\n";
    }
    const std::string file = pl.Data("mass_steps.dat", band.str());
    s << "unset object 1\nunset arrow\nunset label\nset title 'per-step mass: median and 5-95 % band' font ',13'\n";
    s << "set xrange [*:*]\nset yrange [" << lo_t - pad << ":" << hi_t + pad << "]\nset ytics auto\n";
    s << "set xlabel 'time since start of the climb window [s]'\nset ylabel 'mass m_t [t]'\n";
    s << "set arrow from graph 0, first " << lo_t << " to graph 1, first " << lo_t << " nohead dt 2 lc rgb '#4a6fa5' lw 2\n";
    s << "set arrow from graph 0, first " << hi_t << " to graph 1, first " << hi_t << " nohead dt 2 lc rgb '#4a6fa5' lw 2\n";
    s << "set label 1 'MTOW' at graph 0.01, first " << hi_t << " offset 0,0.7 tc rgb '#4a6fa5'\n";
    s << "set label 2 'OEW' at graph 0.01, first " << lo_t << " offset 0,-0.9 tc rgb '#4a6fa5'\n";
    s << "set key top right opaque box font ',11' maxrows 4\n";
    const std::string fill = pl.cairo() ? "fs transparent solid 0.25 noborder" : "fs pattern 4";
    s << "plot for [f=0:" << nf - 1 << "] " << GpString(file) << " index f using 1:2:4 with filledcurves " << fill
      << " lc rgb word(colours, f+1) " << (nf == 1 ? "title '5-95 %'" : "notitle")
      << ", for [f=0:" << nf - 1 << "] " << GpString(file)
      << " index f using 1:3 with lines lw 2 lc rgb word(colours, f+1) "
      << (nf == 1 ? "title 'median'" : nf <= kMaxLegendEntries ? "title sprintf('flight %d median', f+1)" : "notitle")
      << ", for [f=0:" << nf - 1 << "] " << GpString(file)
      << " index f using 1:5 with lines dt 3 lw 1.5 lc rgb 'black' " << (nf == 1 ? "title 'MAP'" : "notitle") << "\n";
    s << "unset multiplot\n";
  }
  pl.Run("mass.png", 1200, step_panel ? 1100 : 800, s.str());
}

// What each phase's points are, in the polar's legend.
const char* PhaseLegend(trajectory::FlightPhase phase) {
  using trajectory::FlightPhase;
  switch (phase) {
    case FlightPhase::kClimb: return "climb, 3,000-10,000 ft";
    case FlightPhase::kClimbHigh: return "climb above 10,000 ft";
    case FlightPhase::kDescent: return "idle descent above 10,000 ft";
    case FlightPhase::kDescentLow: return "idle descent, 10,000-3,000 ft";
    default: return trajectory::ToString(phase);
  }
}

std::vector<PolarCloudGroup> GroupPolarCloud(const TypeFit& fit, const FitData& d) {
  const auto& flights = fit.model.flights;
  std::vector<trajectory::FlightPhase> phases;  // in order of first appearance
  for (const auto& f : flights)
    if (std::find(phases.begin(), phases.end(), f.phase) == phases.end()) phases.push_back(f.phase);
  const bool by_phase = phases.size() > 1;
  std::vector<PolarCloudGroup> groups(by_phase ? phases.size() : flights.size());
  for (int f = 0; f < d.num_flights; ++f) {
    const size_t g = by_phase ? static_cast<size_t>(std::find(phases.begin(), phases.end(), flights[f].phase) -
                                                    phases.begin())
                              : static_cast<size_t>(f);
    for (const auto& r : d.steps[f])
      if (r.has_drag_term && std::isfinite(r.cl) && std::isfinite(r.cd_energy)) {
        groups[g].cl.push_back(r.cl);
        groups[g].cd.push_back(r.cd_energy);
      }
  }
  if (by_phase)
    for (size_t g = 0; g < groups.size(); ++g)
      groups[g].label = std::string(PhaseLegend(phases[g])) + ": " + std::to_string(groups[g].cl.size()) + " steps";
  return groups;
}

// 4. C_D against C_L: per-step data cloud, MAP polar and its 5-95 % band.
void PlotPolar(Plotter& pl, const TypeFit& fit, const Posterior* p, const FitData& d) {
  const std::vector<PolarCloudGroup> groups = GroupPolarCloud(fit, d);
  const int nf = static_cast<int>(groups.size());
  const bool by_phase = !groups.empty() && !groups.front().label.empty();
  std::vector<double> cls, cds;
  std::ostringstream cloud;
  for (const PolarCloudGroup& g : groups) {
    for (size_t i = 0; i < g.cl.size(); ++i) {
      cloud << Fmt("%.7g", g.cl[i]) << ' ' << Fmt("%.7g", g.cd[i]) << '\n';
      cls.push_back(g.cl[i]);
      cds.push_back(g.cd[i]);
    }
    cloud << "\n\n";
  }
  const std::string cloud_file = pl.Data("polar_cloud.dat", cloud.str());
  const double cl_hi = cls.empty() ? 1.0 : std::max(0.1, Quantile(cls, 1.0) * 1.1);
  const double cd0 = fit.map.cd0, k = fit.map.k;
  // Band on a C_L grid.
  const bool have_draws = p && p->draws_per_chain >= 4;
  std::vector<double> d_cd0, d_k;
  if (have_draws) d_cd0 = Pooled(*p, 0, kMaxScatterPoints), d_k = Pooled(*p, 2, kMaxScatterPoints);
  const auto& lp = fit.map.laplace;
  // Var(cd0 + k cl^2) under the Laplace approximation; dk/de < 0, so corr(cd0, k) = -corr(cd0, e).
  const bool laplace_band = !have_draws && std::isfinite(lp.cd0_sd) && std::isfinite(lp.k_sd);
  const double corr_k = std::isfinite(lp.cd0_e_corr) ? -lp.cd0_e_corr : 0.0;
  std::ostringstream grid;
  double curve_hi = -INFINITY, curve_lo = INFINITY;
  std::vector<double> vals(d_cd0.size());
  for (int g = 0; g < kGridPoints; ++g) {
    const double cl = cl_hi * g / (kGridPoints - 1), cl2 = cl * cl;
    const double y = cd0 + k * cl2;
    double lo = NAN, hi = NAN;
    if (have_draws) {
      for (size_t j = 0; j < d_cd0.size(); ++j) vals[j] = d_cd0[j] + d_k[j] * cl2;
      lo = Quantile(vals, 0.05), hi = Quantile(vals, 0.95);
    } else if (laplace_band) {
      const double var = lp.cd0_sd * lp.cd0_sd + cl2 * cl2 * lp.k_sd * lp.k_sd + 2 * cl2 * corr_k * lp.cd0_sd * lp.k_sd;
      const double sd = std::sqrt(std::max(var, 0.0));
      lo = y - 1.645 * sd, hi = y + 1.645 * sd;
    }
    for (double v : {y, lo, hi})
      if (std::isfinite(v)) curve_hi = std::max(curve_hi, v), curve_lo = std::min(curve_lo, v);
    const double med = have_draws ? Quantile(vals, 0.5) : NAN;
    grid << Fmt("%.6g", cl) << ' ' << Fmt("%.9g", y) << ' ' << Fmt("%.9g", lo) << ' ' << Fmt("%.9g", hi) << ' '
         << Fmt("%.9g", med) << '\n';
  }
  const std::string grid_file = pl.Data("polar_grid.dat", grid.str());
  // y range: the curve and the central 98 % of the data, padded; points outside are counted.
  double y_lo = std::min(0.0, curve_lo), y_hi = curve_hi;
  if (!cds.empty()) y_lo = std::min(y_lo, Quantile(cds, 0.01)), y_hi = std::max(y_hi, Quantile(cds, 0.99));
  if (!std::isfinite(y_hi)) y_hi = 0.1;
  const double ypad = 0.08 * (y_hi - y_lo);
  y_lo -= y_lo < 0 ? ypad : 0.0;
  y_hi += ypad * 3.5;  // room for the key
  int outside = 0;
  for (double c : cds) outside += (c < y_lo || c > y_hi) ? 1 : 0;
  std::ostringstream s;
  s << "colours = " << ColourWords(nf) << "\n";
  s << "set title " << GpString(d.header + d.chains_note + ", " + std::to_string(cls.size()) + " steps\ndrag polar C_D = C_{D0} + k C_L^2") << "\n";
  s << "set xlabel 'lift coefficient C_L [-]'\nset ylabel 'drag coefficient C_D [-]'\n";
  s << "set xrange [0:" << Fmt("%.4g", cl_hi) << "]\nset yrange [" << Fmt("%.5g", y_lo) << ":" << Fmt("%.5g", y_hi) << "]\n";
  s << "set format y '%.3f'\nset key top left opaque box lc rgb '#bbbbbb' font ',12' samplen 2 maxrows 8\n";
  s << "set xzeroaxis lt 1 lc rgb '#999999'\n";
  if (outside)
    s << "set label 1 " << GpString(std::to_string(outside) + " of " + std::to_string(cds.size()) +
                                     " data points outside the plotted C_D range")
      << " at graph 0.98, graph 0.04 right tc rgb '#555555'\n";
  const std::string fill = pl.cairo() ? "fs transparent solid 0.3 noborder" : "fs pattern 4";
  const std::string band_title = have_draws ? "5-95 % posterior band" : "5-95 % Laplace band";
  const std::string alpha = pl.cairo() ? "#60" : "#";
  s << "plot ";
  if (have_draws || laplace_band)
    s << GpString(grid_file) << " using 1:3:4 with filledcurves " << fill << " lc rgb '#ff9900' title "
      << GpString(band_title) << ", ";
  // Several flights are told apart by colour only, under one legend entry; several phases each get theirs.
  const char* point_size = cls.size() <= 300 ? "1.1" : "0.6";
  if (by_phase) {
    for (int g = 0; g < nf; ++g)
      s << (g ? ", " : "") << GpString(cloud_file) << " index " << g << " using 1:2 with points pt 7 ps "
        << point_size << " lc rgb ('" << alpha << "'.word(colours, " << g + 1 << ")[2:7]) title "
        << GpString("C_D from the energy balance, " + groups[g].label);
  } else {
    s << "for [f=0:" << nf - 1 << "] " << GpString(cloud_file) << " index f using 1:2 with points pt 7 ps "
      << point_size << " lc rgb ('" << alpha << "'.word(colours, f+1)[2:7]) notitle";
    s << ", NaN with points pt 7 ps 1.1 lc rgb '#1f77b4' title "
      << GpString(std::string("C_D from the energy balance, per step (at the MAP)") +
                  (nf > 1 ? ", one colour per flight" : ""));
  }
  if (have_draws) s << ", " << GpString(grid_file) << " using 1:5 with lines dt 2 lw 2.5 lc rgb '#c06000' title 'posterior median'";
  s << ", " << GpString(grid_file) << " using 1:2 with lines lw 3 lc rgb 'black' title "
    << GpString("MAP polar: C_{D0} = " + Fmt("%.4f", cd0) + ", k = " + Fmt("%.4f", k) + " (e = " +
                Fmt("%.3f", fit.map.e) + ")")
    << "\n";
  pl.Run("drag_polar.png", 1200, 800, s.str());
}

// 5. Delta C_D over time per flight with +-sigma_cd.
void PlotResiduals(Plotter& pl, const TypeFit& fit, const FitData& d) {
  const int nf = d.num_flights;
  std::ostringstream data;
  std::vector<double> all;
  for (int f = 0; f < nf; ++f) {
    const auto& steps = d.steps[f];
    const double t0 = steps.empty() ? 0 : steps.front().time_s;
    for (const auto& r : steps)
      if (r.has_drag_term && std::isfinite(r.delta_cd)) {
        data << Fmt("%.3f", r.time_s - t0) << ' ' << Fmt("%.7g", r.delta_cd) << '\n';
        all.push_back(r.delta_cd);
      }
    data << "\n\n";
  }
  const std::string file = pl.Data("residuals.dat", data.str());
  const double sigma = fit.map.sigma_cd;
  double lim = 2.0 * sigma;
  if (!all.empty()) lim = std::max({lim, std::fabs(Quantile(all, 0.005)), std::fabs(Quantile(all, 0.995))});
  lim *= 1.3;
  int outside = 0;
  for (double v : all) outside += std::fabs(v) > lim ? 1 : 0;
  std::ostringstream s;
  s << "colours = " << ColourWords(nf) << "\n";
  s << "set title " << GpString(d.header + "\nΔC_D = C_D(energy) - C_D(polar) at the MAP, RMS " +
                                Fmt("%.4f", fit.map.rms_delta_cd) + ", σ_{cd} = " + Fmt("%.4f", sigma))
    << "\n";
  s << d.series_words;
  s << (d.segments ? "set xlabel 'time since the start of each phase segment [s]'\n"
                 : "set xlabel 'time since start of the climb window [s]'\n")
    << "set ylabel 'ΔC_D [-]'\n";
  s << "set yrange [" << Fmt("%.5g", -lim) << ":" << Fmt("%.5g", lim) << "]\nset format y '%.3f'\n";
  s << "set key top right opaque box lc rgb '#bbbbbb' font ',11' samplen 2 maxrows 6\n";
  if (outside)
    s << "set label 1 " << GpString(std::to_string(outside) + " points outside the plotted range")
      << " at graph 0.98, graph 0.04 right tc rgb '#555555'\n";
  s << "plot 0 with lines lc rgb '#555555' lw 1 notitle, " << sigma << " with lines dt 2 lw 2 lc rgb '#d62728' title '±σ_{cd}', "
    << -sigma << " with lines dt 2 lw 2 lc rgb '#d62728' notitle, for [f=0:" << nf - 1 << "] " << GpString(file)
    << " index f using 1:2 with linespoints pt 7 ps 0.5 lw 1 lc rgb word(colours, f+1) "
    << (nf > 1 && nf <= kMaxLegendEntries ? d.SeriesTitle() : "notitle")
    << "\n";
  pl.Run("residuals.png", 1200, 800, s.str());
}

}  // namespace

std::vector<PolarCloudGroup> PolarCloudGroups(const TypeFit& fit) {
  if (fit.model.flights.empty() || fit.map.x.empty()) return {};
  return GroupPolarCloud(fit, Collect(fit, nullptr));
}

PlotResult WritePlots(const TypeFit& fit, const Posterior* posterior, const std::string& dir) {
  PlotResult result;
  Plotter pl;
  if (!pl.Open(dir, &result)) return result;
  if (fit.model.flights.empty() || fit.map.x.empty()) {
    result.error = "plots: the fit has no flights or no MAP point";
    return result;
  }
  const FitData d = Collect(fit, posterior);
  const bool draws = posterior && posterior->draws_per_chain >= 4 && !posterior->values.empty();
  if (draws) {
    PlotTraceDensity(pl, fit, *posterior, d);
    PlotJoint(pl, fit, *posterior, d);
  }
  PlotMass(pl, fit, draws ? posterior : nullptr, d);
  PlotPolar(pl, fit, draws ? posterior : nullptr, d);
  PlotResiduals(pl, fit, d);
  pl.Finish();
  return result;
}

}  // namespace ste::fit

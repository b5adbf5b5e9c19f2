// A downstream program built against the installed library with default
// compiler flags: the way another performance tool links the engine. It runs
// the whole pipeline on a bundled flight (read, preprocess, MAP, a short
// posterior), writes and reads a chain as Stan CSV, and destroys everything it
// got from the library. Objects allocated inside libste and freed here (Eigen
// matrices, strings, vectors) are what a flag mismatch between the library and
// its consumers breaks, so every check below owns such objects.
//   ste_consumer <flight.csv> <scratch-dir>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include <ste/aircraft/aircraft_db.h>
#include <ste/fit/pipeline.h>
#include <ste/fit/posterior.h>
#include <ste/mcmc/stan_csv.h>
#include <ste/physics/thrust.h>

namespace {

int failures = 0;

void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "ste_consumer: FAILED: %s\n", what);
    ++failures;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: ste_consumer <flight.csv> <scratch-dir>\n");
    return 2;
  }
  // The thrust model against OpenAP's value (A320 climb at 250 kt TAS,
  // 5,000 ft, 2,000 ft/min: 99,970.136 N, data/reference/thrust_reference.csv).
  {
    const auto a320 = ste::aircraft::AircraftDatabase::Builtin().Find("A320");
    const auto thrust = a320.MakeThrust(ste::physics::ThrustForm::kExact);
    const double f = thrust.Climb<ste::physics::OpenapAtmosphere>(250 * 0.514444, 5000 * 0.3048, 2000 * 0.00508);
    Check(std::fabs(f - 99970.136) < 1e-3, "A320 climb thrust equals OpenAP's");
  }

  ste::fit::FitRequest req;
  req.inputs = {argv[1]};
  const ste::fit::LoadResult loaded = ste::fit::LoadFlights(req);
  Check(loaded.flights.size() == 1 && loaded.flights[0].usable, "the flight is read and preprocessed");
  if (failures) return 1;
  const auto groups = ste::fit::GroupByType(loaded);
  Check(groups.size() == 1, "one type");
  if (failures) return 1;

  ste::fit::TypeFit fit = ste::fit::FitType(loaded, groups[0], req);
  std::printf("%s MAP: C_D0 %.5f, e %.3f, mass %.0f kg\n", fit.typecode.c_str(), fit.map.cd0, fit.map.e,
              fit.map.flight_mass_kg.at(0));
  Check(fit.map.converged, "MAP converged");
  Check(fit.map.cd0 >= 0 && fit.map.cd0 < 0.1, "MAP C_D0 in [0, 0.1)");
  Check(fit.map.flight_mass_kg.at(0) >= fit.aircraft.oew_kg && fit.map.flight_mass_kg.at(0) <= fit.aircraft.mtow_kg,
        "MAP mass within [OEW, MTOW]");

  // A short posterior: enough to exercise the sampler, the recorder and the summaries.
  ste::mcmc::SamplerOptions sampler;
  sampler.chains = 2;
  sampler.warmup = 100;
  sampler.draws = 100;
  sampler.seed = 7;
  {
    const ste::fit::Posterior post = ste::fit::SamplePosterior(fit.model, fit.map, sampler, nullptr, nullptr);
    std::printf("posterior: C_D0 %.5f +- %.5f, e %.3f +- %.3f\n", post.cd0.mean, post.cd0.sd, post.e.mean, post.e.sd);
    Check(post.draws_per_chain == sampler.draws, "every draw was kept");
    Check(post.values.size() == 2 && post.values[0].rows() == sampler.draws, "draws per chain");
    Check(std::isfinite(post.cd0.mean) && std::isfinite(post.e.mean), "finite posterior means");
    Check(post.e.mean > 0 && post.e.mean < 1, "e inside (0, 1)");

    // A chain through Stan CSV and back, then every object is destroyed here.
    const std::string path = std::string(argv[2]) + "/consumer_draws_1.csv";
    {
      ste::mcmc::StanCsvChain chain = ste::fit::PosteriorStanCsv(post, 0, "ste_consumer");
      ste::mcmc::WriteStanCsv(path, chain);
    }
    const ste::mcmc::StanCsvChain back = ste::mcmc::ReadStanCsv(path);
    Check(back.values.rows() == sampler.draws, "Stan CSV rows read back");
    bool has_cd0 = false;
    for (const std::string& c : back.column_names) has_cd0 = has_cd0 || c == "cd0";
    Check(has_cd0, "Stan CSV has a cd0 column");
    Check(back.values.cols() == static_cast<long>(back.column_names.size()), "one value per column");
  }
  {
    // Copies and moves of library objects, destroyed in this translation unit.
    ste::fit::TypeFit copy = fit;
    ste::fit::TypeFit moved = std::move(copy);
    Check(moved.map.cd0 == fit.map.cd0, "a copied fit keeps its values");
  }
  std::printf("%s\n", failures ? "ste_consumer: FAILED" : "ste_consumer: all checks passed");
  return failures ? 1 : 0;
}

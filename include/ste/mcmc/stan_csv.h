// Stan CSV output of one chain, readable by arviz.from_cmdstan() and, with the
// config JSON of WriteStanCsvWithConfig beside it, by cmdstanpy 2's from_csv(),
// in the layout of data/reference/stan_csv_template_chain1.csv:
//   "# key = value" configuration comments (model, method = sample, num_samples,
//   num_warmup, save_warmup, thin, adapt engaged/delta, algorithm = hmc, engine,
//   max_depth, metric, id, seed, output file), the header (lp__ first, then the
//   sampler's __ columns, then parameters with dots for containers: m.1, m.2),
//   for HMC output (>= 7 __ columns) the "# Adaptation terminated" block with
//   step size and inverse metric (diagonal: one line; dense: n lines), the draw
//   rows, and the "#  Elapsed Time:" block.
// Values are written in shortest round-trip form (std::to_chars), so reading
// a file back gives bit-identical doubles. Files are written atomically
// (io::WriteFileAtomically), so readers never see a half-written file.
//
// Example:
//   ste::mcmc::StanCsvChain csv = ste::mcmc::MakeStanCsvChain(result, 0, "ste_b744");
//   csv.values.rightCols(n) = constrained_draws;   // optional: write constrained values
//   ste::mcmc::WriteStanCsv("out/ste_b744_1.csv", csv);
//   ste::mcmc::StanCsvChain back = ste::mcmc::ReadStanCsv("out/ste_b744_1.csv");
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ste/mcmc/run.h"

namespace ste::mcmc {

struct StanCsvChain {
  // Configuration written as comments (and filled from them by the reader).
  std::string model = "ste";
  int num_samples = 0;
  int num_warmup = 0;
  int thin = 1;
  bool save_warmup = false;
  double delta = 0.8;
  std::string engine = "nuts";    // empty: no engine line (Metropolis)
  int max_depth = 10;
  std::string metric = "diag_e";  // "diag_e" or "dense_e"
  int id = 1;                     // 1-based chain id
  uint64_t seed = 0;
  std::string output_file;
  std::vector<std::pair<std::string, std::string>> extra_config;  // more "# key = value" lines
  std::map<std::string, std::string> config;                      // reader: every key found

  std::vector<std::string> column_names;  // lp__, ..__, parameters
  Eigen::MatrixXd values;                 // num_samples x column_names.size()

  bool has_adaptation = true;  // write/read the "# Adaptation terminated" block
  double step_size = 0.0;
  Eigen::VectorXd inv_metric_diag;   // metric == "diag_e"
  Eigen::MatrixXd inv_metric_dense;  // metric == "dense_e"

  double warmup_seconds = 0.0;
  double sampling_seconds = 0.0;
};

// "m[1,2]" -> "m.1.2"; other names unchanged.
std::string StanColumnName(const std::string& name);

// Chain `chain_index` of `result` (unconstrained draws) with its statistics,
// adaptation and timings. has_adaptation is true when the sampler wrote at least
// 7 "__" columns (NUTS); for Metropolis the file is read as fixed-param output.
// @throw std::out_of_range if chain_index is not a chain of result.
StanCsvChain MakeStanCsvChain(const SampleResult& result, int chain_index, const std::string& model);

// @throw std::invalid_argument if values' shape does not match column_names or
//        the inverse metric has the wrong size; io::DataError (exit
//        ErrorKind::kCantCreate) naming the path and the cause if it cannot be written.
void WriteStanCsv(const std::string& path, const StanCsvChain& chain);

// "<stem>_config.json" beside "<stem>.csv": where CmdStan (with
// save_cmdstan_config) puts a CSV's configuration, and where cmdstanpy 2
// looks for it (from_csv and from_output_files refuse a CSV without it).
std::string StanConfigPath(const std::string& csv_path);

// CmdStan's config JSON of one chain: method sample (num_samples, num_warmup,
// save_warmup, thin, adapt, algorithm hmc with engine nuts, max_depth, metric,
// num_chains 1), id, random seed, output file `csv_file_name` (a name without
// directory: cmdstanpy resolves it beside the JSON). A chain's JSON per CSV
// lets cmdstanpy find all chains of a run from any one of them.
std::string StanConfigJson(const StanCsvChain& chain, const std::string& csv_file_name);

// Writes the chain to csv_path and its config JSON to StanConfigPath(csv_path),
// both atomically; the CSV's output file is set to its own name.
// @return the paths written (CSV first). @throw as WriteStanCsv.
std::vector<std::string> WriteStanCsvWithConfig(const std::string& csv_path, StanCsvChain chain);

// Reads a file written by WriteStanCsv (or by CmdStan for the same layout).
// @throw std::runtime_error naming file, line and column on malformed input.
StanCsvChain ReadStanCsv(const std::string& path);

}  // namespace ste::mcmc

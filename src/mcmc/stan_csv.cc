// Stan CSV writer and reader; see include/ste/mcmc/stan_csv.h.
#include "ste/mcmc/stan_csv.h"

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <nlohmann/json.hpp>

#include "ste/io/atomic_file.h"

namespace ste::mcmc {
namespace {

std::string FormatDouble(double x) {
  char buf[64];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, r.ptr);
}

std::string FormatSeconds(double s) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", s);
  return buf;
}

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::vector<std::string> SplitComma(const std::string& s) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(s);
  while (std::getline(in, field, ',')) out.push_back(Trim(field));
  if (!s.empty() && s.back() == ',') out.push_back("");
  return out;
}

[[noreturn]] void Fail(const std::string& path, int line, int column, const std::string& what) {
  throw std::runtime_error("ReadStanCsv: " + path + ":" + std::to_string(line) +
                           (column > 0 ? ":" + std::to_string(column) : std::string()) + ": " + what);
}

double ParseDouble(const std::string& s, const std::string& path, int line, int column) {
  const std::string t = Trim(s);
  if (t.empty()) Fail(path, line, column, "empty value");
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size()) Fail(path, line, column, "not a number: '" + t + "'");
  return v;
}

std::string JoinValues(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) s += ", ";
    s += FormatDouble(v[i]);
  }
  return s;
}

std::string BaseName(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

std::string StanColumnName(const std::string& name) {
  const size_t open = name.find('[');
  if (open == std::string::npos || name.back() != ']') return name;
  std::string out = name.substr(0, open);
  for (const std::string& idx : SplitComma(name.substr(open + 1, name.size() - open - 2))) out += "." + idx;
  return out;
}

StanCsvChain MakeStanCsvChain(const SampleResult& result, int chain_index, const std::string& model) {
  if (chain_index < 0 || chain_index >= static_cast<int>(result.chains.size())) {
    throw std::out_of_range("MakeStanCsvChain: chain_index = " + std::to_string(chain_index) + ", result has " +
                            std::to_string(result.chains.size()) + " chains");
  }
  const ChainResult& c = result.chains[chain_index];
  const SamplerOptions& o = result.options;
  StanCsvChain csv;
  csv.model = model;
  csv.num_samples = static_cast<int>(c.draws.rows());
  csv.num_warmup = c.num_warmup_done;
  csv.delta = o.target_accept;
  // Metropolis output has < 7 "__" columns and is read as fixed_param; the engine
  // key is optional, so it is left out rather than given a value Stan does not know.
  csv.engine = o.algorithm == SamplerOptions::kNuts ? "nuts" : "";
  csv.max_depth = o.max_depth;
  csv.metric = ToString(o.metric);
  csv.id = c.chain_id + 1;
  csv.seed = o.seed;
  csv.output_file = model + "_" + std::to_string(csv.id) + ".csv";
  for (const std::string& s : result.stat_names) csv.column_names.push_back(s);
  for (const std::string& p : result.parameter_names) csv.column_names.push_back(StanColumnName(p));
  csv.values.resize(c.draws.rows(), c.stats.cols() + c.draws.cols());
  csv.values << c.stats, c.draws;
  int num_dunder = 0;
  for (const std::string& s : csv.column_names) num_dunder += EndsWith(s, "__") ? 1 : 0;
  csv.has_adaptation = num_dunder >= 7;
  csv.step_size = c.adaptation.step_size;
  if (c.adaptation.dense) {
    csv.metric = "dense_e";
    csv.inv_metric_dense = c.adaptation.inv_metric_dense;
  } else {
    csv.metric = "diag_e";
    csv.inv_metric_diag = c.adaptation.inv_metric_diag;
  }
  if (o.algorithm == SamplerOptions::kMetropolis) csv.extra_config.push_back({"sampler", "random_walk_metropolis"});
  csv.warmup_seconds = c.warmup_seconds;
  csv.sampling_seconds = c.sampling_seconds;
  return csv;
}

void WriteStanCsv(const std::string& path, const StanCsvChain& chain) {
  const Eigen::Index ncol = static_cast<Eigen::Index>(chain.column_names.size());
  if (ncol == 0 || chain.column_names[0] != "lp__") {
    throw std::invalid_argument("WriteStanCsv: column_names must start with lp__");
  }
  if (chain.values.cols() != ncol) {
    throw std::invalid_argument("WriteStanCsv: values has " + std::to_string(chain.values.cols()) +
                                " columns, column_names has " + std::to_string(ncol));
  }
  const bool dense = chain.metric == "dense_e";
  if (chain.has_adaptation) {
    if (dense && chain.inv_metric_dense.rows() != chain.inv_metric_dense.cols()) {
      throw std::invalid_argument("WriteStanCsv: dense inverse metric is not square");
    }
    if (!dense && chain.inv_metric_diag.size() == 0) {
      throw std::invalid_argument("WriteStanCsv: empty diagonal inverse metric");
    }
  }
  std::ostringstream out;
  out << "# generator = ste\n";
  out << "# model = " << chain.model << "\n";
  out << "# method = sample\n";
  out << "#   sample\n";
  out << "#     num_samples = " << chain.num_samples << "\n";
  out << "#     num_warmup = " << chain.num_warmup << "\n";
  out << "#     save_warmup = " << (chain.save_warmup ? 1 : 0) << "\n";
  out << "#     thin = " << chain.thin << "\n";
  out << "#     adapt\n";
  out << "#       engaged = 1\n";
  out << "#       delta = " << FormatDouble(chain.delta) << "\n";
  out << "#     algorithm = hmc\n";
  out << "#       hmc\n";
  if (!chain.engine.empty()) out << "#         engine = " << chain.engine << "\n";
  out << "#           nuts\n";
  out << "#             max_depth = " << chain.max_depth << "\n";
  out << "#         metric = " << chain.metric << "\n";
  out << "# id = " << chain.id << "\n";
  out << "# random\n";
  out << "#   seed = " << chain.seed << "\n";
  out << "# output\n";
  out << "#   file = " << chain.output_file << "\n";
  for (const auto& kv : chain.extra_config) out << "# " << kv.first << " = " << kv.second << "\n";
  for (Eigen::Index j = 0; j < ncol; ++j) out << (j ? "," : "") << chain.column_names[j];
  out << "\n";
  if (chain.has_adaptation) {
    out << "# Adaptation terminated\n";
    out << "# Step size = " << FormatDouble(chain.step_size) << "\n";
    if (dense) {
      out << "# Elements of inverse mass matrix:\n";
      for (Eigen::Index i = 0; i < chain.inv_metric_dense.rows(); ++i) {
        out << "# " << JoinValues(chain.inv_metric_dense.row(i).transpose()) << "\n";
      }
    } else {
      out << "# Diagonal elements of inverse mass matrix:\n";
      out << "# " << JoinValues(chain.inv_metric_diag) << "\n";
    }
  }
  for (Eigen::Index i = 0; i < chain.values.rows(); ++i) {
    for (Eigen::Index j = 0; j < ncol; ++j) {
      if (j) out << ',';
      out << FormatDouble(chain.values(i, j));
    }
    out << '\n';
  }
  out << "#\n";
  out << "#  Elapsed Time: " << FormatSeconds(chain.warmup_seconds) << " seconds (Warm-up)\n";
  out << "#                " << FormatSeconds(chain.sampling_seconds) << " seconds (Sampling)\n";
  out << "#                " << FormatSeconds(chain.warmup_seconds + chain.sampling_seconds)
      << " seconds (Total)\n";
  out << "#\n";
  io::WriteFileAtomically(path, out.str());
}

std::string StanConfigPath(const std::string& csv_path) {
  const size_t slash = csv_path.find_last_of('/');
  const size_t dot = csv_path.find_last_of('.');
  const std::string stem = dot != std::string::npos && (slash == std::string::npos || dot > slash)
                               ? csv_path.substr(0, dot)
                               : csv_path;
  return stem + "_config.json";
}

std::string StanConfigJson(const StanCsvChain& chain, const std::string& csv_file_name) {
  using nlohmann::json;
  // CmdStan's nesting: a choice is {"value": name, name: {its arguments}}.
  json algorithm;
  if (chain.engine.empty()) {
    // Output without HMC statistics (Metropolis): cmdstanpy reads such a CSV as
    // fixed_param output whatever it is told, so the JSON says so too; the
    // sampler is named by the extra_config key.
    algorithm = {{"value", "fixed_param"}, {"fixed_param", json::object()}};
  } else {
    json engine = {{"value", chain.engine}, {chain.engine, {{"max_depth", chain.max_depth}}}};
    algorithm = {{"value", "hmc"},
                 {"hmc", {{"engine", engine}, {"metric", {{"value", chain.metric}}}, {"stepsize", chain.step_size}}}};
  }
  json sample = {{"num_samples", chain.num_samples},
                 {"num_warmup", chain.num_warmup},
                 {"save_warmup", chain.save_warmup},
                 {"thin", chain.thin},
                 {"adapt", {{"engaged", true}, {"delta", chain.delta}}},
                 {"algorithm", algorithm},
                 {"num_chains", 1}};
  json j;
  // cmdstanpy requires a Stan version; this is the CmdStan release whose CSV
  // and config layout the files follow (sampler statistics, comment blocks).
  j["stan_major_version"] = "2";
  j["stan_minor_version"] = "37";
  j["stan_patch_version"] = "0";
  j["model_name"] = chain.model;
  j["generator"] = "ste";
  j["method"] = {{"value", "sample"}, {"sample", sample}};
  j["id"] = chain.id;
  j["random"] = {{"seed", chain.seed}};
  // Values are written in shortest round-trip form: 17 significant digits at most.
  j["output"] = {{"file", csv_file_name}, {"sig_figs", 17}, {"save_cmdstan_config", true}};
  for (const auto& kv : chain.extra_config) j[kv.first] = kv.second;
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";  // U+FFFD for bytes that are not UTF-8
}

std::vector<std::string> WriteStanCsvWithConfig(const std::string& csv_path, StanCsvChain chain) {
  chain.output_file = BaseName(csv_path);
  WriteStanCsv(csv_path, chain);
  const std::string config = StanConfigPath(csv_path);
  io::WriteFileAtomically(config, StanConfigJson(chain, chain.output_file));
  return {csv_path, config};
}

StanCsvChain ReadStanCsv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("ReadStanCsv: cannot open " + path);
  StanCsvChain chain;
  chain.has_adaptation = false;
  std::vector<std::vector<double>> rows;
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  enum class Expect { kNothing, kDiag, kDense } expect = Expect::kNothing;
  std::vector<std::vector<double>> dense_rows;
  auto parse_values = [&](const std::string& text) {
    std::vector<double> v;
    int col = 0;
    for (const std::string& field : SplitComma(text)) v.push_back(ParseDouble(field, path, line_no, ++col));
    return v;
  };
  while (std::getline(f, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      const std::string body = Trim(line.substr(1));
      if (!header_seen) {
        const size_t eq = body.find('=');
        if (eq != std::string::npos) {
          std::string key = Trim(body.substr(0, eq));
          std::string value = Trim(body.substr(eq + 1));
          const size_t dflt = value.find("(Default)");
          if (dflt != std::string::npos) value = Trim(value.substr(0, dflt));
          chain.config[key] = value;
        }
        continue;
      }
      if (expect == Expect::kDiag) {
        const std::vector<double> v = parse_values(body);
        chain.inv_metric_diag = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
        expect = Expect::kNothing;
        continue;
      }
      if (expect == Expect::kDense) {
        // n rows of n values; n is the length of the first row.
        dense_rows.push_back(parse_values(body));
        if (dense_rows.back().size() != dense_rows.front().size()) {
          Fail(path, line_no, 0, "inverse metric row has wrong length");
        }
        if (dense_rows.size() == dense_rows.front().size()) {
          const Eigen::Index n = static_cast<Eigen::Index>(dense_rows.size());
          chain.inv_metric_dense.resize(n, n);
          for (Eigen::Index i = 0; i < n; ++i) {
            for (Eigen::Index j = 0; j < n; ++j) chain.inv_metric_dense(i, j) = dense_rows[i][j];
          }
          expect = Expect::kNothing;
        }
        continue;
      }
      if (body == "Adaptation terminated") {
        chain.has_adaptation = true;
      } else if (body.rfind("Step size", 0) == 0) {
        const size_t eq = body.find('=');
        if (eq == std::string::npos) Fail(path, line_no, 0, "step size without '='");
        chain.step_size = ParseDouble(body.substr(eq + 1), path, line_no, 0);
      } else if (body == "Diagonal elements of inverse mass matrix:") {
        expect = Expect::kDiag;
        chain.metric = "diag_e";
      } else if (body == "Elements of inverse mass matrix:") {
        expect = Expect::kDense;
        chain.metric = "dense_e";
        dense_rows.clear();
      } else if (body.rfind("Elapsed Time:", 0) == 0) {
        std::istringstream in(body.substr(13));
        in >> chain.warmup_seconds;
      } else if (EndsWith(body, "seconds (Sampling)")) {
        std::istringstream in(body);
        in >> chain.sampling_seconds;
      }
      continue;
    }
    if (!header_seen) {
      chain.column_names = SplitComma(line);
      if (chain.column_names.empty() || chain.column_names[0] != "lp__") {
        Fail(path, line_no, 1, "header must start with lp__");
      }
      header_seen = true;
      continue;
    }
    std::vector<double> row = parse_values(line);
    if (row.size() != chain.column_names.size()) {
      Fail(path, line_no, 0,
           "row has " + std::to_string(row.size()) + " values, header has " +
               std::to_string(chain.column_names.size()));
    }
    rows.push_back(std::move(row));
  }
  if (!header_seen) Fail(path, line_no, 0, "no header line");
  if (expect == Expect::kDense) Fail(path, line_no, 0, "incomplete dense inverse metric");
  chain.values.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(chain.column_names.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    for (size_t j = 0; j < rows[i].size(); ++j) chain.values(i, j) = rows[i][j];
  }
  auto get = [&](const char* key, auto* out) {
    auto it = chain.config.find(key);
    if (it == chain.config.end()) return;
    std::istringstream in(it->second);
    in >> *out;
  };
  get("model", &chain.model);
  get("num_samples", &chain.num_samples);
  get("num_warmup", &chain.num_warmup);
  get("thin", &chain.thin);
  int save_warmup = 0;
  get("save_warmup", &save_warmup);
  chain.save_warmup = save_warmup != 0;
  get("delta", &chain.delta);
  get("engine", &chain.engine);
  get("max_depth", &chain.max_depth);
  get("metric", &chain.metric);
  get("id", &chain.id);
  get("seed", &chain.seed);
  get("file", &chain.output_file);
  return chain;
}

}  // namespace ste::mcmc

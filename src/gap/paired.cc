#include "ste/gap/paired.h"

#include <cmath>

#include "ste/gap/misfit.h"

namespace ste::gap {

PairedGain ComparePaired(const HeldOutMisfit& a, const HeldOutMisfit& b) {
  std::vector<double> d;
  for (size_t i = 0; i < a.blocks.size() && i < b.blocks.size(); ++i)
    for (size_t k = 0; k < a.blocks[i].size() && k < b.blocks[i].size(); ++k) {
      const double diff = a.blocks[i][k] - b.blocks[i][k];
      if (std::isfinite(diff)) d.push_back(diff);
    }
  PairedGain g;
  g.pairs = static_cast<int>(d.size());
  if (d.empty()) {
    g.se = INFINITY;
    return g;
  }
  const auto [mean, se] = MeanAndStandardError(d);
  g.gain = mean;
  g.se = se;
  // A zero spread (identical blocks but for a constant) is a certain gain of
  // that sign; with a zero gain it is no evidence either way.
  g.score = se > 0 ? mean / se : (mean > 0 ? 1e9 : (mean < 0 ? -1e9 : 0.0));
  return g;
}

}  // namespace ste::gap

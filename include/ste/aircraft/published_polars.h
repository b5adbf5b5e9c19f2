// What the published clean polars of transport jets say about C_D0: the 20 types
// of the paper's Table VIII (Sun et al. 2018; data/reference/paper_table_viii.csv,
// column cd0_clean). A fitted clean C_D0 outside [low, high] matches no known
// transport wing: ste_fit warns (fit/pipeline.cc), and ste_gap's reference-polar
// check takes it as evidence of an effect without a mark on the residuals.
#pragma once

namespace ste::aircraft {

inline constexpr double kPublishedCleanCd0Low = 0.012;     // the A388
inline constexpr double kPublishedCleanCd0High = 0.033;
inline constexpr double kPublishedCleanCd0Mean = 0.0247;   // of the 20
inline constexpr double kPublishedCleanCd0Sd = 0.0053;
inline constexpr double kPublishedCleanCd0Median = 0.0241;  // of a log-normal fit

}  // namespace ste::aircraft

// One name per flight: the file's stem, with its position where stems repeat.
#include <gtest/gtest.h>

#include "ste/fit/pipeline.h"

namespace ste::fit {
namespace {

TEST(FlightNames, StemOfEachFile) {
  using Files = std::vector<std::string>;
  EXPECT_EQ(FlightNames(Files{"data/examples/B744_7c4779_202007220528_climb.csv", "x/A320_a.CSV.GZ", "plain",
                              "<stdin>", "dir.v2/flight.gz"}),
            (std::vector<std::string>{"B744_7c4779_202007220528_climb", "A320_a", "plain", "<stdin>", "flight"}));
}

TEST(FlightNames, RepeatedStemsGetTheirPosition) {
  EXPECT_EQ(FlightNames(std::vector<std::string>{"a/climb.csv", "other.csv", "b/climb.csv.gz"}),
            (std::vector<std::string>{"climb#1", "other", "climb#3"}));
}

}  // namespace
}  // namespace ste::fit

// What every command prints alike (shoal/core/text.hpp): numbers in messages and clock times of
// ETAs, against the exact texts the commands' messages have always had.
#include <gtest/gtest.h>

#include "shoal/core/text.hpp"

namespace shoal {
namespace {

TEST(Text, exact_is_the_shortest_text_that_reads_back) {
  EXPECT_EQ(exact(0.01), "0.01");
  EXPECT_EQ(exact(1e-10), "1e-10");
  EXPECT_EQ(exact(9.0), "9");
  EXPECT_EQ(exact(0.1 + 0.2), "0.30000000000000004");
}

TEST(Text, significant_is_printf_g) {
  EXPECT_EQ(significant(1.0 / 3.0), "0.333333");
  EXPECT_EQ(significant(1e6), "1e+06");
  EXPECT_EQ(significant(2.5), "2.5");
  EXPECT_EQ(significant(0.1, 17), "0.10000000000000001");  // the XDMF's times
  EXPECT_EQ(significant(0.123456, 3), "0.123");           // the study's tables
}

TEST(Text, clock_time_rounds_to_the_second) {
  EXPECT_EQ(clock_time(0.0), "0:00");
  EXPECT_EQ(clock_time(59.4), "0:59");
  EXPECT_EQ(clock_time(59.5), "1:00");
  EXPECT_EQ(clock_time(3599.0), "59:59");
  EXPECT_EQ(clock_time(3600.0), "1:00:00");
  EXPECT_EQ(clock_time(90061.0), "25:01:01");  // a run's and an analysis's hours go on
  EXPECT_EQ(clock_time(90061.0, true), "1d 1:01:01");  // the sweep's estimates count days
  EXPECT_EQ(clock_time(86399.0, true), "23:59:59");
}

}  // namespace
}  // namespace shoal

// The shared checks of every executable: numbers read whole and finite, ranges quoted in
// engineering notation, outputs complete or absent.
#include "suffusion/tools/atomic_file.hpp"
#include "suffusion/tools/number_text.hpp"
#include "suffusion/tools/physical_range.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

using namespace suffusion::tools;

TEST(NumberText, OnlyWholeFiniteNumbersAreRead)
{
  double value = 0;
  EXPECT_TRUE(parse_finite_number("100e3", value));
  EXPECT_EQ(value, 100e3);
  EXPECT_TRUE(parse_finite_number("-0.5", value));
  EXPECT_EQ(value, -0.5);
  for (const char *text : {"nan", "NaN", "inf", "-inf", "1e400", "", "abc", "1.5x", "1,5"})
    EXPECT_FALSE(parse_finite_number(text, value)) << text;
}

TEST(NumberText, EngineeringNotationIsShort)
{
  EXPECT_EQ(engineering(0), "0");
  EXPECT_EQ(engineering(0.9), "0.9");
  EXPECT_EQ(engineering(100), "100");
  EXPECT_EQ(engineering(100e6), "100e6");
  EXPECT_EQ(engineering(1e-6), "1e-6");
  EXPECT_EQ(engineering(2.5e8), "250e6");
  EXPECT_EQ(engineering(-4.2e-5), "-42e-6");
  EXPECT_EQ(engineering(999999.9), "1e6");
  // The largest double, which CLI11's PositiveNumber printed with 309 digits.
  EXPECT_EQ(engineering(std::numeric_limits<double>::max()), "179.8e306");
  EXPECT_EQ(engineering(NAN), "nan");
}

TEST(PhysicalRange, RefusesNonFiniteValuesAndQuotesItsBounds)
{
  const PhysicalRange stress = open_low(0, 1e9, "Pa");
  EXPECT_EQ(stress.text(), "(0, 1e9] Pa");
  EXPECT_TRUE(stress.contains(1e9));
  EXPECT_FALSE(stress.contains(0));
  EXPECT_FALSE(stress.contains(NAN));
  EXPECT_FALSE(closed(-HUGE_VAL, HUGE_VAL).contains(HUGE_VAL));
  EXPECT_EQ(stress.violation(0), "value 0 is out of range (0, 1e9] Pa");
  EXPECT_EQ(stress.violation(NAN), "value nan is not a finite number");
  EXPECT_EQ(stress.violation(1e5), "");
}

TEST(AtomicFile, NothingUntilCommitted)
{
  const std::string path = ::testing::TempDir() + "atomic_file_test.txt";
  std::filesystem::remove(path);
  {
    AtomicFile file(path);
    file.stream() << "half";
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_TRUE(std::filesystem::exists(path + ".partial"));
  }
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  EXPECT_FALSE(std::filesystem::exists(path));
  write_file_atomically(path, "whole\n");
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  EXPECT_THROW(AtomicFile(::testing::TempDir() + "no/such/directory/file.txt"), std::invalid_argument);
}

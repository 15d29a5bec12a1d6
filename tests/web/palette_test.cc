#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "web/plot/plot.h"

namespace fftune::plot {
namespace {

void expect_distinct(const std::vector<std::string>& names) {
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = i + 1; j < names.size(); ++j)
      EXPECT_FALSE(method_color(names[i]) == method_color(names[j])) << names[i] << " vs " << names[j];
}

TEST(MethodColor, SameNameSameColourWhateverTheCase) {
  EXPECT_EQ(method_color("ilc"), method_color("ILC"));
  EXPECT_EQ(method_color("basis+ilc"), method_color(" Basis+ILC "));
  EXPECT_EQ(method_color("feedback"), method_color("no_feedforward"));
  EXPECT_EQ(method_color("acc"), method_color("basis"));
}

TEST(MethodColor, MethodsComparedTogetherAreDistinct) {
  expect_distinct({"zpetc", "zmetc", "nmpzitc", "noilc", "basis", "basis_ls", "iv", "mdi", "mdi_ls", "ilc", "feedback", "reference"});
}

TEST(MethodColor, PipelineStagesAreDistinct) {
  expect_distinct({"no_feedforward", "basis", "basis+ilc", "basis+training_ilc", "basis+deltaf", "basis+deltaf_d0", "reference"});
}

TEST(MethodColor, LoopTransferFunctionsAreDistinct) {
  expect_distinct({"plant", "controller", "loop", "sensitivity", "complementary", "reference"});
}

TEST(MethodColor, LtvTuningCurvesAreDistinct) { expect_distinct({"feedback", "lti", "ltv"}); }

TEST(MethodColor, UnknownNamesGetAStableHashedPaletteColour) {
  // Independent FNV-1a 64 oracle: the colour must not depend on std::hash or the build.
  auto fnv = [](const std::string& s) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
    return h;
  };
  for (std::string name : {"my_method", "lqr", "h-infinity", "x"}) {
    EXPECT_EQ(method_color(name), palette_color(static_cast<std::size_t>(fnv(name) % 10))) << name;
  }
}

TEST(PaletteColor, IsTableauTenAndCycles) {
  EXPECT_EQ(palette_color(0), rgb(0x1F77B4));
  EXPECT_EQ(palette_color(3), rgb(0xD62728));
  EXPECT_EQ(palette_color(10), palette_color(0));
}

TEST(ColormapColor, EndsAreMatplotlibsPublishedValues) {
  // matplotlib _cm_listed: viridis[0] = #440154, viridis[255] = #FDE725; magma #000004 … #FCFDBF.
  EXPECT_EQ(colormap_color(ColorMap::viridis, 0.0), rgb(0x440154));
  EXPECT_EQ(colormap_color(ColorMap::viridis, 1.0), rgb(0xFDE725));
  EXPECT_EQ(colormap_color(ColorMap::magma, 0.0), rgb(0x000004));
  EXPECT_EQ(colormap_color(ColorMap::magma, 1.0), rgb(0xFCFDBF));
  EXPECT_EQ(colormap_color(ColorMap::viridis, -3.0), colormap_color(ColorMap::viridis, 0.0));
  EXPECT_EQ(colormap_color(ColorMap::viridis, 7.0), colormap_color(ColorMap::viridis, 1.0));
}

TEST(ColormapColor, ViridisLightnessIncreases) {
  // Perceptually uniform maps rise monotonically in lightness; luma is a fair proxy.
  double previous = -1.0;
  for (int i = 0; i <= 255; i += 5) {
    const Color c = colormap_color(ColorMap::viridis, i / 255.0);
    const double luma = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
    EXPECT_GT(luma, previous - 0.5) << i;
    previous = luma;
  }
}

}  // namespace
}  // namespace fftune::plot

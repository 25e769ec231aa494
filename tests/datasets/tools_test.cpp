#include "sarbench/datasets/tools.hpp"

#include <gtest/gtest.h>

#include <set>

#include "sarbench/core/error.hpp"

namespace sarbench::datasets {
namespace {

// 1000 images as in the paper, 900 with objects.
CocoGroundTruth thousand() {
  CocoGroundTruth gt;
  gt.category_ids = {1};
  gt.category_names[1] = "person";
  for (std::int64_t i = 1; i <= 1000; ++i) {
    gt.image_ids.push_back(i);
    gt.image_files[i] = "img" + std::to_string(10000 + i) + ".jpg";
    gt.image_sizes[i] = {640, 480};
    if (i % 10 != 0)
      gt.annotations.push_back({i, i, 1, {0, 0, i % 50 + 1.0, 20}, (i % 50 + 1.0) * 20, false});
  }
  return gt;
}

TEST(Split, PaperRatiosStratifiedDeterministicAndComplete) {
  const CocoGroundTruth gt = thousand();
  const auto s = split_images(gt, {0.7, 0.2, 0.1}, 42);
  ASSERT_EQ(s.size(), 3U);
  EXPECT_EQ(s[0].name, "train");
  EXPECT_EQ(s[0].images.size(), 700U);
  EXPECT_EQ(s[1].images.size(), 200U);
  EXPECT_EQ(s[2].images.size(), 100U);
  EXPECT_EQ(s[0].without_objects, 70);  // 10 % of every split is empty
  EXPECT_EQ(s[1].without_objects, 20);
  EXPECT_EQ(s[2].without_objects, 10);
  std::set<std::int64_t> all;
  for (const auto& x : s) all.insert(x.images.begin(), x.images.end());
  EXPECT_EQ(all.size(), 1000U);
  EXPECT_EQ(split_images(gt, {0.7, 0.2, 0.1}, 42)[2].images, s[2].images);
  EXPECT_NE(split_images(gt, {0.7, 0.2, 0.1}, 43)[2].images, s[2].images);
}

TEST(Split, BadRatiosAreUsageErrors) {
  const CocoGroundTruth gt = thousand();
  EXPECT_THROW(split_images(gt, {0.7, 0.2, 0.2}, 1), UsageError);
  EXPECT_THROW(split_images(gt, {1.2, -0.2}, 1), UsageError);
  EXPECT_THROW(split_images(gt, {0.5, 0.5}, 1, {"a"}), UsageError);
}

TEST(Stats, CountsHistogramAndSmallShare) {
  const DatasetStats s = dataset_stats(thousand());
  EXPECT_EQ(s.images, 1000);
  EXPECT_EQ(s.images_without_objects, 100);
  EXPECT_EQ(s.annotations, 900);
  std::int64_t n = 0;
  for (const auto c : s.size_counts) n += c;
  EXPECT_EQ(n, 900);
  EXPECT_EQ(s.small + s.medium + s.large, 900);
  EXPECT_EQ(s.large, 0);
  ASSERT_EQ(s.classes.size(), 1U);
  EXPECT_EQ(s.classes[0].images, 900);
  ASSERT_EQ(s.image_sizes.size(), 1U);
  EXPECT_EQ(s.image_sizes[0].second, 1000);
}

}  // namespace
}  // namespace sarbench::datasets

#include "stem/core/paged_array.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "stem/core/random.h"

namespace stem {
namespace {

constexpr std::int64_t kPage = PagedArray<int>::kPageSize;

TEST(PagedArray, MatchesADenseVectorUnderRandomWrites) {
  const std::int64_t size = 7 * kPage + 123;  // a partial last page
  PagedArray<std::int32_t> paged;
  paged.assign(size, -1);
  std::vector<std::int32_t> dense(static_cast<std::size_t>(size), -1);
  Random random(3);
  for (int n = 0; n < 20000; ++n) {
    const std::int64_t a = random.uniformInt(0, size - 1);
    if (random.uniform() < 0.5) {
      const auto v = static_cast<std::int32_t>(random.uniformInt(-5, 5));
      paged.ref(a) = v;
      dense[static_cast<std::size_t>(a)] = v;
    } else {
      ASSERT_EQ(paged.get(a), dense[static_cast<std::size_t>(a)]) << "address " << a;
    }
  }
  for (std::int64_t a = 0; a < size; ++a)
    ASSERT_EQ(paged.get(a), dense[static_cast<std::size_t>(a)]);
}

TEST(PagedArray, ReadsDoNotAllocateAndWritesAllocateOnePage) {
  PagedArray<float> paged;
  paged.assign(100 * kPage, 2.5f);
  const std::size_t empty_bytes = paged.memoryBytes();
  for (std::int64_t a = 0; a < paged.size(); a += 97) ASSERT_EQ(paged.get(a), 2.5f);
  EXPECT_EQ(paged.allocatedPages(), 0);
  EXPECT_EQ(paged.memoryBytes(), empty_bytes);

  paged.ref(5 * kPage + 1) = 1.0f;
  paged.ref(5 * kPage + 7) = 1.0f;  // same page
  EXPECT_EQ(paged.allocatedPages(), 1);
  EXPECT_TRUE(paged.isAllocated(5 * kPage));
  EXPECT_FALSE(paged.isAllocated(6 * kPage));
  EXPECT_EQ(paged.memoryBytes(), empty_bytes + static_cast<std::size_t>(kPage) * sizeof(float));
  EXPECT_EQ(paged.get(5 * kPage), 2.5f);  // the rest of the page keeps the fill value
  EXPECT_EQ(paged.get(5 * kPage + 1), 1.0f);
}

TEST(PagedArray, NewPagesStartWithTheInitializersValues) {
  PagedArray<std::int64_t> paged;
  const std::int64_t size = 3 * kPage + 10;
  paged.assign(size, 1, [](std::int64_t first, std::int64_t count, std::int64_t* out) {
    for (std::int64_t k = 0; k < count; ++k) out[k] = 1000 + first + k;
  });
  EXPECT_EQ(paged.get(2 * kPage + 3), 1);  // unallocated: the fill value
  paged.ref(2 * kPage) += 1;
  EXPECT_EQ(paged.get(2 * kPage), 1000 + 2 * kPage + 1);
  EXPECT_EQ(paged.get(2 * kPage + 3), 1000 + 2 * kPage + 3);
  paged.ref(size - 1) += 0;  // the partial last page
  EXPECT_EQ(paged.get(size - 1), 1000 + size - 1);
}

TEST(PagedArray, ForEachPageVisitsTheAllocatedPagesInOrderWithTheirLengths) {
  PagedArray<std::uint8_t> paged;
  const std::int64_t size = 4 * kPage + 5;
  paged.assign(size, 0);
  paged.ref(size - 1) = 1;
  paged.ref(kPage) = 1;
  std::vector<std::pair<std::int64_t, std::int64_t>> visited;
  paged.forEachPage([&](std::int64_t first, std::int64_t count, std::uint8_t* values) {
    visited.emplace_back(first, count);
    std::fill(values, values + count, std::uint8_t{7});
  });
  ASSERT_EQ(visited.size(), 2u);
  EXPECT_EQ(visited[0], std::make_pair(kPage, kPage));
  EXPECT_EQ(visited[1], std::make_pair(4 * kPage, std::int64_t{5}));
  EXPECT_EQ(paged.get(kPage + 9), 7);
  EXPECT_EQ(paged.get(0), 0);

  paged.assign(size, 3);  // assign frees every page
  EXPECT_EQ(paged.allocatedPages(), 0);
  EXPECT_EQ(paged.get(kPage), 3);
}

}  // namespace
}  // namespace stem

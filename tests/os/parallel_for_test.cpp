// parallel_for: every index runs exactly once whatever the job count, and an
// exception from a body reaches the caller after all threads have joined.
#include "dcservo/os/parallel_for.hpp"

#include <atomic>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace {

TEST(ParallelFor, EveryIndexRunsExactlyOnce) {
  for (unsigned jobs : {0U, 1U, 2U, 3U, 8U}) {
    std::vector<std::atomic<int>> hits(1000);
    dcservo::io::parallel_for(hits.size(), jobs, [&](std::size_t i) { hits[i].fetch_add(1); });
    for (std::size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i].load(), 1) << "index " << i << " jobs " << jobs;
  }
}

TEST(ParallelFor, ZeroCountRunsNothing) {
  int calls = 0;
  dcservo::io::parallel_for(0, 4, [&](std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelFor, FirstExceptionReachesTheCaller) {
  std::atomic<int> ran{0};
  EXPECT_THROW(dcservo::io::parallel_for(100, 2,
                                         [&](std::size_t i) {
                                           ran.fetch_add(1);
                                           if (i == 10) throw std::runtime_error("run 10 failed");
                                         }),
               std::runtime_error);
  EXPECT_GE(ran.load(), 11);
}

TEST(ParallelFor, ResolveJobsIsAtLeastOne) {
  EXPECT_GE(dcservo::io::resolve_jobs(0), 1U);
  EXPECT_EQ(dcservo::io::resolve_jobs(3), 3U);
}

}  // namespace

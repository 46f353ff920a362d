#include <gtest/gtest.h>

#include "skinning/synthetic.h"
#include "test_data.h"

TEST(Smoke, LoadsEveryDataset) {
  for (const auto& name : skinning::test::availableDatasets()) {
    const auto* c = skinning::test::dataset(name);
    ASSERT_NE(c, nullptr);
    EXPECT_GT(c->mesh.vertexCount(), 0) << name;
  }
}

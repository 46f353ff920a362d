#pragma once
// Test access to the reference datasets in ../shared/data.
//
// The folder comes from the environment variable SKINNING_SHARED_DATA, else the
// path configured at build time. Datasets are loaded once per test process and
// shared. Tests that need one use SKINNING_REQUIRE_DATASET, which skips the test
// with a clear message when ../shared is absent.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "skinning/character.h"

namespace skinning::test {

std::filesystem::path sharedDataDir();
// The project's own data/ folder (default character).
std::filesystem::path projectDataDir();
// Names of the datasets present (sub-folders with a rest.obj), sorted.
std::vector<std::string> availableDatasets();
// The loaded dataset, or nullptr when it is not present.
const Character* dataset(const std::string& name);
// Reference handles of a dataset (handles.dmat); the dataset must be present.
const Eigen::VectorXi& referenceHandles(const std::string& name);

// Real weights for a plugin's tests without linking another plugin's code: the
// weight solver plugin `solver` (default: harmonic) loaded at run time from the
// default plugin search path (SKINNING_PLUGIN_PATH, the build tree's or the
// installed SDK's plugin folder), as the tools load it. c: the character,
// handles: #V bone indices or -1. Returns #V x K. Throws Error when no such
// plugin is found (the message lists the search path) or the solver fails.
// parameters: "key=value" each, as on the command line.
Eigen::MatrixXd solverWeights(const Character& c, const Eigen::VectorXi& handles,
                              const std::string& solver = "harmonic", const std::vector<std::string>& parameters = {});

// The message of the skinning::Error that f throws, or "" when it throws none.
std::string errorOf(const std::function<void()>& f);

}  // namespace skinning::test

#define SKINNING_REQUIRE_DATASET(variable, name)                                                  \
  const ::skinning::Character* variable = ::skinning::test::dataset(name);                        \
  if (!variable)                                                                                  \
  GTEST_SKIP() << "dataset '" << (name) << "' not found in " << ::skinning::test::sharedDataDir() \
               << " (is ../shared beside the checkout?)"

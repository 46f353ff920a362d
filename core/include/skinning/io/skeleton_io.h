#pragma once
// Skeleton files.
//
// .skel (this project's datasets): one line per bone "b hx hy hz tx ty tz" (bone
// index = order of the b lines), one line per hierarchy edge "p PARENT CHILD",
// '#' comments and blank lines.
//
// .tgf (libigl's Trivial Graph Format): joint lines "index x y z", a line "#", then
// bone lines "a b [flags...]" (head joint a, tail joint b), optionally another "#"
// section. A bone's parent is the bone whose tail joint is its head joint.
#include <filesystem>
#include <ostream>

#include "skinning/skeleton.h"

namespace skinning::io {

// Both throw FileError naming the file and line on malformed input, and on an
// invalid hierarchy (cycle, two parents, missing bone, zero-length bone).
Skeleton readSkel(const std::filesystem::path& path);
Skeleton readTgf(const std::filesystem::path& path);
// Chooses the reader by extension (.skel or .tgf).
Skeleton readSkeleton(const std::filesystem::path& path);

// Writes a .skel; the path version is all-or-nothing (output_file.h).
void writeSkel(const std::filesystem::path& path, const Skeleton& skeleton);
void writeSkel(std::ostream& out, const Skeleton& skeleton);

}  // namespace skinning::io

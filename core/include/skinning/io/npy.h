#pragma once
// NumPy .npy arrays (format version 1.0), for frame sequences and matrices that
// other tools load directly: numpy.load(path) in Python, or any .npy reader.
//
// Layout: the magic "\x93NUMPY", version 1 0, a little-endian uint16 header
// length, an ASCII dict {'descr': '<f8' or '<f4', 'fortran_order': False,
// 'shape': (...), } padded with spaces and a final '\n' so the data starts at a
// multiple of 64 bytes; then the values in C (row-major) order, little-endian.
//
// A matrix #V x 3 is written as shape (#V, 3) (x y z of a vertex together); a
// sequence of F frames as shape (F, #V, 3).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <ostream>
#include <vector>

#include <Eigen/Core>

#include "skinning/mesh.h"

namespace skinning::io {

enum class NpyType { Float64, Float32 };

// The header for an array of `shape` (C order). Output: the bytes before the data.
std::string npyHeader(NpyType type, const std::vector<std::int64_t>& shape);

// Appends M's values row by row (shape (rows, cols)) as `type` to out.
void writeNpyRows(std::ostream& out, const Eigen::MatrixXd& M, NpyType type);

// M as one .npy of shape (rows, cols); all-or-nothing (output_file.h), Error
// naming the file on failure.
void writeNpy(const std::filesystem::path& path, const Eigen::MatrixXd& M, NpyType type = NpyType::Float64);

// `frames` matrices of `rows` x 3, produced one at a time by frame(i, V), as one
// .npy of shape (frames, rows, 3); all-or-nothing. frame must leave V rows x 3
// (Error otherwise, and nothing is written).
void writeNpyFrames(const std::filesystem::path& path, std::int64_t frames, Eigen::Index rows, NpyType type,
                    const std::function<void(std::int64_t, Eigen::MatrixXd&)>& frame);

// The same as float32 ('<f4') frames filled in place: frame(i, V) writes frame
// i into V, a #rows x 3 row-major float buffer (the layout of the frame in the
// file), whose bytes are then written as they are: no double frame, no
// conversion (e.g. Session::deform's float overload). All-or-nothing.
void writeNpyFramesFloat(const std::filesystem::path& path, std::int64_t frames, Eigen::Index rows,
                         const std::function<void(std::int64_t, Eigen::Ref<PositionsF>)>& frame);

// An array read back: its shape and its values in C order, as doubles.
struct NpyArray {
  std::vector<std::int64_t> shape;
  std::vector<double> values;
};

// Reads a little-endian '<f8' or '<f4' C-order .npy (version 1.0 or 2.0).
// Throws FileError naming the file for anything else, a bad header or data that
// is shorter or longer than the shape says.
NpyArray readNpy(const std::filesystem::path& path);

}  // namespace skinning::io

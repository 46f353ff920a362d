#pragma once
// Checked reading of glTF 2.0 accessors (the typed views on binary buffers) from a model loaded by tinygltf.
//
// tinygltf parses the JSON and loads the buffers, but leaves most index and byte ranges unchecked. Everything an
// accessor refers to is checked here before a single byte is read: the accessor, bufferView and buffer indices,
// the element type and component type against what the caller accepts, the byte stride, the bufferView's range
// inside its buffer and the accessor's last element inside its bufferView, and the same for sparse accessors'
// indices and values. Any violation is a FileError naming the file, what the accessor was read for and the problem.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace tinygltf {
class Model;
}

namespace skinning::plugins::gltf {

// count x N values, one row per element (N = 1 SCALAR, 2..4 VECn, 16 MAT4 in glTF's column-major order).
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// How integer components are turned into numbers.
enum class IntegerValues {
  kRaw,         // as integers (indices, joint indices)
  kNormalized,  // glTF's normalized rule: unsigned c / (2^n - 1), signed max(c / (2^(n-1) - 1), -1)
};

// What an accessor must be for one use.
struct AccessorUse {
  std::string what;                 // for messages, e.g. "POSITION of mesh 0 ('Body') primitive 1"
  std::vector<int> types;           // accepted TINYGLTF_TYPE_* values
  std::vector<int> componentTypes;  // accepted TINYGLTF_COMPONENT_TYPE_* values
  IntegerValues integers = IntegerValues::kRaw;
};

// Reads accessor `index` of `model` as a count x N matrix of doubles, for the use `use`.
// Inputs: model (buffers loaded), index (any int: range-checked), use, file (for FileError messages).
// Output: count x N values; an accessor without a bufferView reads as zeros (then its sparse substitution, if any).
// Throws FileError on any index or byte range outside its container, a type or component type `use` does not
// accept, a byteStride that is not a multiple of 4 in [element size, 252], sparse indices beyond the accessor, and
// on non-finite values (NaN or infinity in a float accessor).
RowMatrixXd readAccessor(const tinygltf::Model& model, int index, const AccessorUse& use, const std::string& file);

// Number of elements of accessor `index` (0 for an index out of range); no data is read.
std::size_t accessorCount(const tinygltf::Model& model, int index);

// "SCALAR", "VEC3", ... and "FLOAT", "UNSIGNED_SHORT", ... for messages.
std::string typeName(int type);
std::string componentTypeName(int componentType);

}  // namespace skinning::plugins::gltf

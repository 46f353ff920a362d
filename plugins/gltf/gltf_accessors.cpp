#include "gltf_accessors.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "skinning/error.h"

namespace skinning::plugins::gltf {
namespace {

// Accessors without a bufferView are all zeros; this many elements at most (a hostile count must not allocate
// gigabytes from a few bytes of JSON).
constexpr std::size_t kMaxZeroElements = std::size_t{1} << 24;

int componentSize(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

// Rows and columns of an element: (n, 1) for SCALAR/VECn, (n, n) for MATn; (0, 0) for anything else.
std::pair<int, int> shape(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return {1, 1};
    case TINYGLTF_TYPE_VEC2:
      return {2, 1};
    case TINYGLTF_TYPE_VEC3:
      return {3, 1};
    case TINYGLTF_TYPE_VEC4:
      return {4, 1};
    case TINYGLTF_TYPE_MAT2:
      return {2, 2};
    case TINYGLTF_TYPE_MAT3:
      return {3, 3};
    case TINYGLTF_TYPE_MAT4:
      return {4, 4};
    default:
      return {0, 0};
  }
}

// Byte layout of one element: size, and the offset of each component (matrix columns start on 4-byte boundaries).
struct ElementLayout {
  std::size_t size = 0;
  std::vector<std::size_t> offsets;
};

ElementLayout layoutOf(int type, int componentType) {
  const auto [rows, columns] = shape(type);
  const std::size_t c = static_cast<std::size_t>(componentSize(componentType));
  ElementLayout layout;
  if (columns == 1) {
    for (int r = 0; r < rows; ++r) layout.offsets.push_back(r * c);
    layout.size = rows * c;
    return layout;
  }
  const std::size_t columnBytes = (rows * c + 3) / 4 * 4;
  for (int col = 0; col < columns; ++col)
    for (int r = 0; r < rows; ++r) layout.offsets.push_back(col * columnBytes + r * c);
  layout.size = columns * columnBytes;
  return layout;
}

template <class T>
double convert(T value, IntegerValues integers) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<double>(value);
  } else {
    if (integers == IntegerValues::kRaw) return static_cast<double>(value);
    constexpr double kMax = static_cast<double>(std::numeric_limits<T>::max());
    return std::max(static_cast<double>(value) / kMax, -1.0);
  }
}

// Decodes `count` elements starting at `base`, `stride` bytes apart, into rows [first, first + count) of out.
template <class T>
void decode(const unsigned char* base, std::size_t stride, std::size_t count, const ElementLayout& layout,
            IntegerValues integers, RowMatrixXd& out, const std::vector<std::size_t>* rowsOf = nullptr) {
  const std::size_t n = layout.offsets.size();
  for (std::size_t i = 0; i < count; ++i) {
    const unsigned char* element = base + i * stride;
    double* row = out.data() + (rowsOf ? (*rowsOf)[i] : i) * n;
    for (std::size_t c = 0; c < n; ++c) {
      T value;
      std::memcpy(&value, element + layout.offsets[c], sizeof(T));
      row[c] = convert(value, integers);
    }
  }
}

void decodeAny(int componentType, const unsigned char* base, std::size_t stride, std::size_t count,
               const ElementLayout& layout, IntegerValues integers, RowMatrixXd& out,
               const std::vector<std::size_t>* rowsOf = nullptr) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return decode<std::int8_t>(base, stride, count, layout, integers, out, rowsOf);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return decode<std::uint8_t>(base, stride, count, layout, integers, out, rowsOf);
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return decode<std::int16_t>(base, stride, count, layout, integers, out, rowsOf);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return decode<std::uint16_t>(base, stride, count, layout, integers, out, rowsOf);
    case TINYGLTF_COMPONENT_TYPE_INT:
      return decode<std::int32_t>(base, stride, count, layout, integers, out, rowsOf);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return decode<std::uint32_t>(base, stride, count, layout, integers, out, rowsOf);
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return decode<float>(base, stride, count, layout, integers, out, rowsOf);
    default:
      return;  // rejected before
  }
}

class Checker {
 public:
  Checker(const tinygltf::Model& model, const std::string& file, std::string what)
      : model_(model), file_(file), what_(std::move(what)) {}

  [[noreturn]] void fail(const std::string& problem) const { throw FileError(file_, 0, what_ + ": " + problem); }

  // The bytes of bufferView `index`, checked to lie inside its buffer; `role` names it in messages.
  const unsigned char* view(int index, const std::string& role, std::size_t& length) const {
    if (index < 0 || static_cast<std::size_t>(index) >= model_.bufferViews.size())
      fail(role + " names bufferView " + std::to_string(index) + ", but the file has " +
           std::to_string(model_.bufferViews.size()));
    const tinygltf::BufferView& v = model_.bufferViews[index];
    if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= model_.buffers.size())
      fail("bufferView " + std::to_string(index) + " names buffer " + std::to_string(v.buffer) + ", but the file has " +
           std::to_string(model_.buffers.size()));
    const std::size_t size = model_.buffers[v.buffer].data.size();
    if (v.byteOffset > size || v.byteLength > size - v.byteOffset)
      fail("bufferView " + std::to_string(index) + " (bytes " + std::to_string(v.byteOffset) + " to " +
           std::to_string(v.byteOffset) + " + " + std::to_string(v.byteLength) + ") lies beyond the end of buffer " +
           std::to_string(v.buffer) + " (" + std::to_string(size) + " bytes; is the .bin truncated?)");
    length = v.byteLength;
    return model_.buffers[v.buffer].data.data() + v.byteOffset;
  }

  // Checks that `count` elements of `elementSize` bytes, `stride` apart from `offset`, fit in `length` bytes.
  void fits(std::size_t offset, std::size_t stride, std::size_t count, std::size_t elementSize, std::size_t length,
            const std::string& role, int viewIndex) const {
    if (count == 0) return;
    const bool ok = offset <= length && elementSize <= length - offset &&
                    (count - 1) <= (length - offset - elementSize) / std::max<std::size_t>(stride, 1);
    if (!ok)
      fail(role + ": " + std::to_string(count) + " elements of " + std::to_string(elementSize) + " bytes, " +
           std::to_string(stride) + " apart from byte " + std::to_string(offset) +
           ", run beyond the end of bufferView " + std::to_string(viewIndex) + " (" + std::to_string(length) +
           " bytes)");
  }

 private:
  const tinygltf::Model& model_;
  const std::string& file_;
  std::string what_;
};

std::string list(const std::vector<int>& values, std::string (*name)(int)) {
  std::string s;
  for (int v : values) s += (s.empty() ? "" : ", ") + name(v);
  return s;
}

}  // namespace

std::string typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "type " + std::to_string(type);
  }
}

std::string componentTypeName(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT:
      return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT";
    default:
      return "component type " + std::to_string(componentType);
  }
}

std::size_t accessorCount(const tinygltf::Model& model, int index) {
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size()) return 0;
  return model.accessors[index].count;
}

RowMatrixXd readAccessor(const tinygltf::Model& model, int index, const AccessorUse& use, const std::string& file) {
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size())
    throw FileError(file, 0,
                    use.what + ": accessor " + std::to_string(index) + " does not exist (the file has " +
                        std::to_string(model.accessors.size()) + ")");
  const tinygltf::Accessor& a = model.accessors[index];
  const Checker check(model, file, use.what + " (accessor " + std::to_string(index) + ")");
  if (std::find(use.types.begin(), use.types.end(), a.type) == use.types.end())
    check.fail("is " + typeName(a.type) + ", expected " + list(use.types, typeName));
  if (std::find(use.componentTypes.begin(), use.componentTypes.end(), a.componentType) == use.componentTypes.end())
    check.fail("has components of " + componentTypeName(a.componentType) + ", expected " +
               list(use.componentTypes, componentTypeName));
  const ElementLayout layout = layoutOf(a.type, a.componentType);
  const std::size_t n = layout.offsets.size();

  RowMatrixXd out;
  if (a.bufferView >= 0) {
    std::size_t length = 0;
    const unsigned char* bytes = check.view(a.bufferView, "the accessor", length);
    const std::size_t declared = model.bufferViews[a.bufferView].byteStride;
    if (declared != 0 && (declared < layout.size || declared > 252 || declared % 4 != 0))
      check.fail("bufferView " + std::to_string(a.bufferView) + " has byteStride " + std::to_string(declared) +
                 " (must be a multiple of 4 from the element size " + std::to_string(layout.size) + " to 252)");
    const std::size_t stride = declared != 0 ? declared : layout.size;
    check.fits(a.byteOffset, stride, a.count, layout.size, length, "the accessor", a.bufferView);
    out.resize(static_cast<Eigen::Index>(a.count), static_cast<Eigen::Index>(n));
    decodeAny(a.componentType, bytes + a.byteOffset, stride, a.count, layout, use.integers, out);
  } else {
    if (a.count > kMaxZeroElements)
      check.fail("has no bufferView and " + std::to_string(a.count) + " elements (at most " +
                 std::to_string(kMaxZeroElements) + " are read as zeros)");
    out = RowMatrixXd::Zero(static_cast<Eigen::Index>(a.count), static_cast<Eigen::Index>(n));
  }

  if (a.sparse.isSparse) {
    const auto& s = a.sparse;
    if (s.count < 1 || static_cast<std::size_t>(s.count) > a.count)
      check.fail("sparse count " + std::to_string(s.count) + " outside 1.." + std::to_string(a.count));
    if (s.indices.byteOffset < 0 || s.values.byteOffset < 0) check.fail("sparse byteOffset is negative");
    const std::size_t count = static_cast<std::size_t>(s.count);
    const int indexType = s.indices.componentType;
    if (indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      check.fail("sparse indices have components of " + componentTypeName(indexType) +
                 ", expected UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    std::size_t indexLength = 0, valueLength = 0;
    const unsigned char* indexBytes = check.view(s.indices.bufferView, "sparse indices", indexLength);
    const unsigned char* valueBytes = check.view(s.values.bufferView, "sparse values", valueLength);
    const ElementLayout indexLayout = layoutOf(TINYGLTF_TYPE_SCALAR, indexType);
    check.fits(static_cast<std::size_t>(s.indices.byteOffset), indexLayout.size, count, indexLayout.size, indexLength,
               "sparse indices", s.indices.bufferView);
    check.fits(static_cast<std::size_t>(s.values.byteOffset), layout.size, count, layout.size, valueLength,
               "sparse values", s.values.bufferView);
    RowMatrixXd indices(static_cast<Eigen::Index>(count), 1);
    decodeAny(indexType, indexBytes + s.indices.byteOffset, indexLayout.size, count, indexLayout, IntegerValues::kRaw,
              indices);
    std::vector<std::size_t> rows(count);
    for (std::size_t i = 0; i < count; ++i) {
      if (indices(static_cast<Eigen::Index>(i), 0) >= static_cast<double>(a.count))
        check.fail("sparse index " + std::to_string(static_cast<std::uint64_t>(indices(i, 0))) +
                   " beyond the accessor's " + std::to_string(a.count) + " elements");
      rows[i] = static_cast<std::size_t>(indices(static_cast<Eigen::Index>(i), 0));
    }
    decodeAny(a.componentType, valueBytes + s.values.byteOffset, layout.size, count, layout, use.integers, out, &rows);
  }

  if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT && !out.allFinite()) {
    for (Eigen::Index i = 0; i < out.rows(); ++i)
      if (!out.row(i).allFinite()) check.fail("element " + std::to_string(i) + " is not finite (NaN or infinity)");
  }
  return out;
}

}  // namespace skinning::plugins::gltf

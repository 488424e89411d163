#include "kinematics/meshes/stl.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

namespace kinematics::meshes {
namespace {

constexpr std::size_t kHeaderBytes = 80;
constexpr std::size_t kPreambleBytes = kHeaderBytes + 4;
constexpr std::size_t kTriangleBytes = 50;  // 12 float32 + uint16 attribute

static_assert(std::numeric_limits<float>::is_iec559, "STL floats are IEEE-754 binary32");

std::uint32_t read_u32_le(const std::byte* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) {
    v = (v << 8U) | std::to_integer<std::uint32_t>(p[i]);
  }
  return v;
}

float read_f32_le(const std::byte* p) {
  const std::uint32_t bits = read_u32_le(p);
  return std::bit_cast<float>(bits);
}

bool starts_with_solid(std::span<const std::byte> bytes) {
  constexpr char kSolid[] = "solid";
  if (bytes.size() < sizeof kSolid - 1) return false;
  for (std::size_t i = 0; i + 1 < sizeof kSolid; ++i) {
    if (std::to_integer<char>(bytes[i]) != kSolid[i]) return false;
  }
  return true;
}

}  // namespace

hal::Result<Mesh> parse_stl(std::span<const std::byte> bytes, const std::string& name) {
  auto fail = [&name](const std::string& why) {
    hal::Error e = hal::failure(why);
    e.file = name;
    return e;
  };
  if (bytes.size() < kPreambleBytes) {
    return fail("truncated binary STL: " + std::to_string(bytes.size()) +
                " bytes, fewer than the 84 of header and triangle count");
  }
  const std::uint64_t count = read_u32_le(bytes.data() + kHeaderBytes);
  const std::uint64_t expected = kPreambleBytes + kTriangleBytes * count;
  if (expected != bytes.size()) {
    const bool ascii = starts_with_solid(bytes);
    std::string why = "binary STL size mismatch: the header announces " + std::to_string(count) +
                      " triangles (" + std::to_string(expected) + " bytes), the file has " +
                      std::to_string(bytes.size()) + " bytes";
    if (expected > bytes.size()) {
      why += " (truncated)";
    } else {
      why += " (trailing bytes)";
    }
    if (ascii) why += "; it starts with \"solid\": ASCII STL is not supported";
    return fail(why);
  }
  if (count == 0) return fail("binary STL has no triangles");

  Mesh mesh;
  mesh.name = name;
  mesh.triangles.resize(static_cast<std::size_t>(count));
  const std::byte* p = bytes.data() + kPreambleBytes;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t, p += kTriangleBytes) {
    for (std::size_t k = 0; k < 3; ++k) {
      Vec3 v;
      for (std::size_t c = 0; c < 3; ++c) {
        const float f = read_f32_le(p + 12 + 12 * k + 4 * c);  // skip the stored normal
        v[static_cast<Eigen::Index>(c)] = static_cast<double>(f);
      }
      if (!v.allFinite()) {
        return fail("triangle " + std::to_string(t) + " vertex " + std::to_string(k) +
                    ": coordinate is not finite (NaN or infinity)");
      }
      if (v.cwiseAbs().maxCoeff() > kMaxCoordinate) {
        return fail("triangle " + std::to_string(t) + " vertex " + std::to_string(k) +
                    ": coordinate beyond 10 m (a mesh in millimetres?)");
      }
      mesh.triangles[t].v[k] = v;
    }
  }
  return mesh;
}

hal::Result<Mesh> read_stl(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    hal::Error e = hal::failure("cannot open");
    e.file = path;
    return e;
  }
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    hal::Error e = hal::failure("read error");
    e.file = path;
    return e;
  }
  std::vector<std::byte> bytes(raw.size());
  if (!raw.empty()) std::memcpy(bytes.data(), raw.data(), raw.size());
  return parse_stl(bytes, path);
}

std::vector<Vec3> unique_vertices(const Mesh& mesh) {
  std::vector<Vec3> all;
  all.reserve(3 * mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    for (const Vec3& v : t.v) all.push_back(v);
  }
  auto less = [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::sort(all.begin(), all.end(), less);
  all.erase(std::unique(all.begin(), all.end(), [](const Vec3& a, const Vec3& b) { return a == b; }),
            all.end());
  return all;
}

Mesh transformed(const Mesh& mesh, const Iso3& pose) {
  Mesh out;
  out.name = mesh.name;
  out.triangles.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    out.triangles.push_back(Triangle{{pose * t.v[0], pose * t.v[1], pose * t.v[2]}});
  }
  return out;
}

double surface_area(const Mesh& mesh) {
  double a = 0.0;
  for (const Triangle& t : mesh.triangles) a += 0.5 * (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]).norm();
  return a;
}

double enclosed_volume(const Mesh& mesh) {
  double v = 0.0;
  for (const Triangle& t : mesh.triangles) v += t.v[0].dot(t.v[1].cross(t.v[2]));
  return v / 6.0;
}

}  // namespace kinematics::meshes

#include "mesh/test_meshes.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>

namespace ultron::test {

std::vector<const Mesh*> pointers(const std::vector<Mesh>& frames) {
  std::vector<const Mesh*> p;
  for (const Mesh& m : frames) p.push_back(&m);
  return p;
}

Mesh cube() {
  Mesh m;
  for (int i = 0; i < 8; ++i) {
    m.positions.push_back(static_cast<float>(i & 1));
    m.positions.push_back(static_cast<float>((i >> 1) & 1));
    m.positions.push_back(static_cast<float>((i >> 2) & 1));
  }
  m.triangles = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  return m;
}

Mesh cube_with_attributes() {
  Mesh m = cube();
  for (size_t i = 0; i < 8; ++i) {
    for (int k = 0; k < 3; ++k) m.normals.push_back(m.positions[3 * i + k] * 2 - 1);
    m.uvs.push_back(0.125f * static_cast<float>(i));
    m.uvs.push_back(1.0f - 0.125f * static_cast<float>(i));
    m.colors.insert(m.colors.end(), {static_cast<uint8_t>(30 * i), static_cast<uint8_t>(255 - 30 * i),
                                     static_cast<uint8_t>(7 * i), static_cast<uint8_t>(200 + i)});
  }
  m.color_channels = 4;
  return m;
}

Mesh square(float z) {
  Mesh m;
  m.positions = {0, 0, z, 1, 0, z, 1, 1, z, 0, 1, z};
  m.triangles = {0, 1, 2, 0, 2, 3};
  return m;
}

Mesh grid(int w, int h) {
  Mesh m;
  for (int y = 0; y <= h; ++y)
    for (int x = 0; x <= w; ++x) m.positions.insert(m.positions.end(), {float(x) / w, float(y) / w, 0.f});
  auto v = [&](int x, int y) { return static_cast<uint32_t>(y * (w + 1) + x); };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.triangles.insert(m.triangles.end(), {v(x, y), v(x + 1, y), v(x + 1, y + 1), v(x, y), v(x + 1, y + 1), v(x, y + 1)});
  return m;
}

Mesh seamed_grid(int w) {
  Mesh m = grid(w, w);
  const size_t n = m.vertex_count();
  std::vector<uint32_t> copy(n, UINT32_MAX);
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    uint32_t* f = &m.triangles[3 * t];
    const double cx = (m.positions[3 * f[0]] + m.positions[3 * f[1]] + m.positions[3 * f[2]]) / 3.0;
    if (cx < 0.5) continue;
    for (int k = 0; k < 3; ++k) {
      if (std::fabs(m.positions[3 * f[k]] - 0.5f) > 1e-6f) continue;
      if (copy[f[k]] == UINT32_MAX) {
        copy[f[k]] = static_cast<uint32_t>(m.vertex_count());
        m.positions.insert(m.positions.end(), {m.positions[3 * f[k]], m.positions[3 * f[k] + 1], m.positions[3 * f[k] + 2]});
      }
      f[k] = copy[f[k]];
    }
  }
  m.color_channels = 3;
  m.colors.assign(3 * m.vertex_count(), 0);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const bool right = v >= n || m.positions[3 * v] > 0.5f + 1e-6f;
    m.colors[3 * v + (right ? 2 : 0)] = 255;
  }
  return m;
}

std::vector<uint8_t> bytes_of(const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); }

std::string temp_dir(const std::string& name) {
  const char* base = std::getenv("TMPDIR");
  std::string dir = std::string(base ? base : "/tmp") + "/ultron_test_" + std::to_string(::getpid()) + "_" + name;
  std::string cmd = "rm -rf '" + dir + "'";
  if (std::system(cmd.c_str()) != 0) return dir;
  ::mkdir(dir.c_str(), 0755);
  return dir;
}

}  // namespace ultron::test

#include "surface_transfer.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "two_cores.h"

namespace ultron::tracking {
namespace {

void triangle_normal(const double* a, const double* b, const double* c, double out[3]) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  out[0] = u[1] * v[2] - u[2] * v[1];
  out[1] = u[2] * v[0] - u[0] * v[2];
  out[2] = u[0] * v[1] - u[1] * v[0];
}

double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Puts back (to `before`) the moved corners of every triangle `spoilt(f)`
// (f: its three corners) calls spoilt, pass after pass while a pass still
// puts something back (undoing one vertex can spoil its neighbour's
// triangle), at most `max_passes` times; returns how many it put back.
template <class Spoilt>
size_t put_back_corners(const std::vector<uint32_t>& tri, const std::vector<double>& before, int max_passes,
                        Spoilt&& spoilt, std::vector<char>* moved, std::vector<double>* positions) {
  std::vector<double>& p = *positions;
  size_t reverted = 0;
  for (int pass = 0; pass < max_passes; ++pass) {
    size_t undone = 0;
    for (size_t t = 0; t + 2 < tri.size(); t += 3) {
      const uint32_t* f = &tri[t];
      if (!spoilt(f)) continue;
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = f[k];
        if (!(*moved)[v]) continue;
        for (int c = 0; c < 3; ++c) p[3 * v + c] = before[3 * v + c];
        (*moved)[v] = 0;
        ++undone;
      }
    }
    reverted += undone;
    if (undone == 0) break;
  }
  return reverted;
}

// The key vertex landed around frame vertex v, as a search start.
bool hint_of(const std::vector<double>& key, const std::vector<uint32_t>& hint_vertex,
             const std::vector<uint32_t>& vertex_triangle, size_t v, SurfaceQuery::Hit* hint) {
  const uint32_t near = hint_vertex[v];
  if (near == UINT32_MAX || vertex_triangle[near] == UINT32_MAX) return false;
  hint->point = {key[3 * near], key[3 * near + 1], key[3 * near + 2]};
  hint->triangle = vertex_triangle[near];
  return true;
}

}  // namespace

ProjectionResult project_onto(const Target& target, const std::vector<uint32_t>& tri, double spacing,
                              const std::vector<const SurfaceQuery::Hit*>& hints, std::vector<double>* positions,
                              std::vector<double>* distances, std::vector<uint32_t>* hit_triangles) {
  ProjectionResult out;
  std::vector<double>& p = *positions;
  const std::vector<double> before = p;
  const auto normals = vertex_normals(p, tri);
  const size_t n = p.size() / 3;
  std::vector<char> moved(n, 0);
  std::vector<double> unmoved_distance(n, 0.0);
  distances->assign(n, 0.0);
  hit_triangles->assign(n, UINT32_MAX);
  const double limit2 = 0.25 * spacing * spacing;
  // The vertices are independent (each reads the positions as they were
  // and writes its own): half on each core.
  split_on_two_cores(n, [&](size_t first, size_t last) {
    for (size_t v = first; v < last; ++v) {
      if (normals[v][0] == 0 && normals[v][1] == 0 && normals[v][2] == 0) continue;  // not on a face
      const double* from = &before[3 * v];
      // Walked from the hint's triangle, a few edges away, where the answer
      // is near; else the tree.
      const bool hinted = v < hints.size() && hints[v];
      const SurfaceQuery::Hit hit = closest_near(target, from, hinted ? hints[v]->triangle : UINT32_MAX, hinted ? hints[v] : nullptr);
      unmoved_distance[v] = (*distances)[v] = std::sqrt(hit.squared_distance);
      (*hit_triangles)[v] = hit.triangle;
      if (!(spacing > 0) || hit.squared_distance > limit2) continue;
      if (dot(normals[v].data(), normal_at(target, hit).data()) < 0.5) continue;
      for (int k = 0; k < 3; ++k) p[3 * v + k] = hit.point[k];
      moved[v] = 1;
      (*distances)[v] = 0;
    }
  });
  out.projected = static_cast<size_t>(std::count(moved.begin(), moved.end(), 1));
  std::vector<char> kept = moved;
  out.reverted = undo_flips(before, tri, &kept, positions);
  out.projected -= out.reverted;
  for (size_t v = 0; v < n; ++v)
    if (moved[v] && !kept[v]) (*distances)[v] = unmoved_distance[v];
  return out;
}

size_t undo_flips(const std::vector<double>& before, const std::vector<uint32_t>& tri, std::vector<char>* moved,
                  std::vector<double>* positions) {
  const std::vector<double>& p = *positions;
  // Twice over at most: undoing one vertex can reveal another.
  return put_back_corners(
      tri, before, 2,
      [&](const uint32_t* f) {
        double nb[3], na[3];
        triangle_normal(&before[3 * f[0]], &before[3 * f[1]], &before[3 * f[2]], nb);
        triangle_normal(&p[3 * f[0]], &p[3 * f[1]], &p[3 * f[2]], na);
        const double ab = std::sqrt(dot(nb, nb)), aa = std::sqrt(dot(na, na));
        return !(dot(na, nb) > 0 && aa >= 0.05 * ab);
      },
      moved, positions);
}

double frame_to_key(const Mesh& frame, const SurfaceQuery& key_surface, const std::vector<double>& key,
                    const std::vector<uint32_t>& key_triangles, const std::vector<uint32_t>& hint_vertex,
                    const std::vector<uint32_t>& vertex_triangle, std::vector<double>* pull,
                    std::vector<double>* pull_weight) {
  std::vector<char> used(frame.vertex_count(), 0);
  for (uint32_t v : frame.triangles) used[v] = 1;
  double sum = 0;
  size_t count = 0;
  SurfaceQuery::Hit last;
  for (size_t v = 0; v < frame.vertex_count(); ++v) {
    if (!used[v]) continue;
    const double q[3] = {frame.positions[3 * v], frame.positions[3 * v + 1], frame.positions[3 * v + 2]};
    SurfaceQuery::Hit hit, hint;
    if (hint_of(key, hint_vertex, vertex_triangle, v, &hint)) {
      hit = key_surface.closest(q, hint);
    } else if (count > 0) {
      // No key vertex landed around it: the previous frame vertex's answer
      // (meshes number nearby vertices close together) is a fair start.
      hit = key_surface.closest(q, last);
    } else {
      hit = key_surface.closest(q);
    }
    last = hit;
    sum += hit.squared_distance;
    ++count;
    const uint32_t* f = &key_triangles[3 * hit.triangle];
    float corner[3][3];
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) corner[k][c] = static_cast<float>(key[3 * f[k] + c]);
    double w[3];
    barycentric(hit.point.data(), corner[0], corner[1], corner[2], w);
    for (int k = 0; k < 3; ++k) {
      const double wk = std::max(0.0, w[k]);
      (*pull_weight)[f[k]] += wk;
      for (int c = 0; c < 3; ++c) (*pull)[3 * f[k] + c] += wk * (q[c] - hit.point[c]);
    }
  }
  return count ? sum / double(count) : 0.0;
}

double frame_samples_to_key(const Mesh& frame, const SurfaceSamples& samples, const SurfaceQuery& key_surface,
                            const SurfaceWalk& key_walk, const std::vector<float>& key_positions,
                            const std::vector<uint32_t>& hint_vertex, const std::vector<uint32_t>& vertex_triangle,
                            double zero_below, double walk_reach, double exact_over) {
  const size_t count = samples.origin.size();
  const size_t vertices = samples.vertex_samples;
  // Per frame vertex, the key triangle its sample found: an area sample,
  // or a vertex with no key vertex landed around it, starts from a corner's
  // or a neighbour's, a walk of a few steps.
  std::vector<uint32_t> found(frame.vertex_count(), UINT32_MAX);
  std::vector<double> squared(count);
  std::vector<SurfaceQuery::Hit> hits(count);
  // The samples `which`, each walk started from triangle `start_of(i)`
  // (UINT32_MAX: nowhere known, the tree alone), half on each core.
  auto measure = [&](const std::vector<size_t>& which, auto&& start_of) {
    split_on_two_cores(which.size(), [&](size_t first, size_t last) {
      for (size_t j = first; j < last; ++j) {
        const size_t i = which[j];
        const double* q = &samples.points[3 * i];
        // Without a start (no key vertex landed on this part of the frame)
        // the tree builds its search tree for unhinted queries, once.
        const SurfaceQuery::Hit hit =
            closest_exactly(key_walk, key_surface, key_positions.data(), q, start_of(i), walk_reach);
        hits[i] = hit;
        squared[i] = hit.squared_distance < zero_below * zero_below ? 0.0 : hit.squared_distance;
        if (i < vertices) found[samples.origin[i]] = hit.triangle;
      }
    });
  };
  std::vector<uint32_t> start(frame.vertex_count(), UINT32_MAX);
  std::vector<size_t> hinted, unhinted;
  for (size_t i = 0; i < vertices; ++i) {
    const uint32_t near = hint_vertex[samples.origin[i]];
    if (near != UINT32_MAX && vertex_triangle[near] != UINT32_MAX) {
      start[samples.origin[i]] = vertex_triangle[near];
      hinted.push_back(i);
    } else {
      unhinted.push_back(i);
    }
  }
  auto vertex_start = [&](size_t i) { return start[samples.origin[i]]; };
  measure(hinted, vertex_start);
  if (!unhinted.empty()) {
    // Starts spread from the vertices measured along the triangles, until
    // no triangle joins a vertex without one to a vertex with one.
    for (bool spread = true; spread;) {
      spread = false;
      for (size_t t = 0; t < frame.triangle_count(); ++t) {
        const uint32_t* f = &frame.triangles[3 * t];
        uint32_t from = UINT32_MAX;
        for (int k = 0; k < 3 && from == UINT32_MAX; ++k) from = found[f[k]] != UINT32_MAX ? found[f[k]] : start[f[k]];
        if (from == UINT32_MAX) continue;
        for (int k = 0; k < 3; ++k)
          if (start[f[k]] == UINT32_MAX) start[f[k]] = from, spread = true;
      }
    }
    measure(unhinted, vertex_start);
  }
  std::vector<size_t> area(count - vertices);
  for (size_t j = 0; j < area.size(); ++j) area[j] = vertices + j;
  measure(area, [&](size_t i) {
    const uint32_t* f = &frame.triangles[3 * size_t(samples.origin[i])];
    for (int k = 0; k < 3; ++k)
      if (found[f[k]] != UINT32_MAX) return found[f[k]];
    return UINT32_MAX;
  });
  auto mean = [&] {
    double sum = 0;
    for (double d2 : squared) sum += d2;
    return count ? sum / double(count) : 0.0;
  };
  const double bound = mean();
  if (!(bound > exact_over)) return bound;
  // Over it, the walks taken are asked of the tree, from where they ended
  // (the tree's answers are exact already).
  std::vector<size_t> walked;
  for (size_t i = 0; i < count; ++i)
    if (squared[i] > 0 && hits[i].squared_distance <= walk_reach * walk_reach) walked.push_back(i);
  split_on_two_cores(walked.size(), [&](size_t first, size_t last) {
    for (size_t j = first; j < last; ++j) {
      const size_t i = walked[j];
      const double d2 = key_surface.closest(&samples.points[3 * i], hits[i]).squared_distance;
      squared[i] = d2 < zero_below * zero_below ? 0.0 : d2;
    }
  });
  return mean();
}

std::vector<uint32_t> nearest_along_edges(const Mesh& mesh, const std::vector<uint32_t>& sources) {
  const size_t n = mesh.vertex_count();
  std::vector<std::vector<uint32_t>> adj(n);
  for (size_t t = 0; t < mesh.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = mesh.triangles[3 * t + k], b = mesh.triangles[3 * t + (k + 1) % 3];
      adj[a].push_back(b);
      adj[b].push_back(a);
    }
  std::vector<uint32_t> nearest(n, UINT32_MAX), queue;
  queue.reserve(n);
  for (uint32_t i = 0; i < sources.size(); ++i) {
    if (nearest[sources[i]] != UINT32_MAX) continue;
    nearest[sources[i]] = i;
    queue.push_back(sources[i]);
  }
  for (size_t head = 0; head < queue.size(); ++head) {
    const uint32_t v = queue[head];
    for (uint32_t u : adj[v]) {
      if (nearest[u] != UINT32_MAX) continue;
      nearest[u] = nearest[v];
      queue.push_back(u);
    }
  }
  return nearest;
}

namespace {

// Facing away from `turned` (the key triangle's area normal turned with its
// neighbourhood, deformation_graph.h), or collapsed to under 1% of the key's
// area (a triangle degenerate in the key has nothing to keep).
bool bad_against_key(const uint32_t* f, const std::array<double, 3>& turned, const std::vector<double>& p) {
  if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) return false;
  double nd[3];
  triangle_normal(&p[3 * f[0]], &p[3 * f[1]], &p[3 * f[2]], nd);
  const double ak = std::sqrt(dot(turned.data(), turned.data())), ad = std::sqrt(dot(nd, nd));
  if (ak == 0) return false;
  return dot(turned.data(), nd) <= 0 || ad < 0.01 * ak;
}

}  // namespace

size_t count_bad_triangles(const Mesh& key, const std::vector<std::array<double, 3>>& turned,
                           const std::vector<double>& p) {
  size_t bad = 0;
  for (size_t t = 0; t < key.triangle_count(); ++t) bad += bad_against_key(&key.triangles[3 * t], turned[t], p);
  return bad;
}

size_t undo_new_bad_triangles(const Mesh& key, const std::vector<std::array<double, 3>>& turned,
                              const std::vector<double>& before, std::vector<char>* moved,
                              std::vector<double>* positions) {
  const std::vector<double>& p = *positions;
  return put_back_corners(
      key.triangles, before, 16,
      [&](const uint32_t* f) {
        const auto& n = turned[size_t(f - key.triangles.data()) / 3];
        return bad_against_key(f, n, p) && !bad_against_key(f, n, before);
      },
      moved, positions);
}

void transfer_attributes(const Target& target, Mesh* m) {
  const Mesh& t = *target.mesh;
  const bool colors = m->has_colors() && t.color_channels == m->color_channels;
  const bool normals = m->has_normals() && t.has_normals();
  if (!colors && !normals) return;
  for (size_t v = 0; v < m->vertex_count(); ++v) {
    const double q[3] = {m->positions[3 * v], m->positions[3 * v + 1], m->positions[3 * v + 2]};
    const SurfaceQuery::Hit hit = closest_anywhere(target, q);
    const uint32_t* f = &t.triangles[3 * hit.triangle];
    double w[3];
    barycentric(hit.point.data(), &t.positions[3 * f[0]], &t.positions[3 * f[1]], &t.positions[3 * f[2]], w);
    if (colors) {
      for (int c = 0; c < m->color_channels; ++c) {
        double x = 0;
        for (int k = 0; k < 3; ++k) x += w[k] * t.colors[t.color_channels * f[k] + c];
        m->colors[m->color_channels * v + c] = static_cast<uint8_t>(x < 0 ? 0 : x > 255 ? 255 : std::lround(x));
      }
    }
    if (normals) {
      double nrm[3] = {0, 0, 0};
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) nrm[c] += w[k] * t.normals[3 * f[k] + c];
      const double l = std::sqrt(dot(nrm, nrm));
      for (int c = 0; c < 3; ++c) m->normals[3 * v + c] = static_cast<float>(l > 0 ? nrm[c] / l : 0);
    }
  }
}

}  // namespace ultron::tracking

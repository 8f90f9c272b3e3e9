#include "point_matching.h"

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <deque>
#include <utility>

namespace ultron::codec {
namespace {

uint64_t cell_key(int32_t x, int32_t y, int32_t z) {
  // Grid values are below 2^22 (kMaxGridBits), offset by one for the -1 neighbour.
  return (uint64_t(uint32_t(x + 1)) << 42) | (uint64_t(uint32_t(y + 1)) << 21) | uint64_t(uint32_t(z + 1));
}
uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; }

// Lists of values per owner in one array, each list in the order put.
struct Lists {
  std::vector<uint32_t> start, values;
  struct Range {
    const uint32_t *b, *e;
    const uint32_t* begin() const { return b; }
    const uint32_t* end() const { return e; }
  };
  Range of(size_t owner) const { return {values.data() + start[owner], values.data() + start[owner + 1]}; }
};
// `each(put)` calls put(owner, value) for every pair, the same way twice
// (once to count, once to fill).
template <class Each>
Lists group(size_t owners, Each&& each) {
  Lists l;
  l.start.assign(owners + 1, 0);
  each([&](uint32_t owner, uint32_t) { ++l.start[owner + 1]; });
  for (size_t i = 0; i < owners; ++i) l.start[i + 1] += l.start[i];
  l.values.resize(l.start[owners]);
  std::vector<uint32_t> fill(l.start.begin(), l.start.end() - 1);
  each([&](uint32_t owner, uint32_t value) { l.values[fill[owner]++] = value; });
  return l;
}

}  // namespace

Result<std::vector<uint32_t>> match_decoded_points(const std::vector<int32_t>& source_q,
                                                   const std::vector<uint32_t>& source_triangles,
                                                   const std::vector<int32_t>& decoded_q,
                                                   const std::vector<uint32_t>& decoded_triangles) {
  const size_t points = decoded_q.size() / 3;
  // Sorted (key, value) lists rather than hash maps of vectors: a key frame
  // has one list entry per vertex and per directed edge, and a vector per
  // hash entry cost more allocations than the whole match.
  using Entry = std::pair<uint64_t, uint32_t>;
  std::vector<Entry> by_cell;
  by_cell.reserve(source_q.size() / 3);
  for (uint32_t v = 0; v < source_q.size() / 3; ++v)
    by_cell.emplace_back(cell_key(source_q[3 * v], source_q[3 * v + 1], source_q[3 * v + 2]), v);
  std::sort(by_cell.begin(), by_cell.end());
  // Directed edge of a source face -> the face's third vertex.
  std::vector<Entry> third;
  third.reserve(source_triangles.size());
  for (size_t t = 0; t + 2 < source_triangles.size(); t += 3) {
    const uint32_t* f = &source_triangles[t];
    for (int k = 0; k < 3; ++k) third.emplace_back(edge_key(f[k], f[(k + 1) % 3]), f[(k + 2) % 3]);
  }
  std::sort(third.begin(), third.end());
  auto entries = [](const std::vector<Entry>& list, uint64_t key) {
    return std::equal_range(list.begin(), list.end(), Entry{key, 0},
                            [](const Entry& a, const Entry& b) { return a.first < b.first; });
  };
  auto has_edge = [&](uint64_t key) {
    const auto range = entries(third, key);
    return range.first != range.second;
  };

  // Candidates: the source vertices in the point's cell; Draco's float
  // rounding can put a point one cell away, so look around when the cell is
  // empty. Per-point lists live in one array (an offset and a live count
  // each), not in a vector per point.
  std::vector<uint32_t> candidate_start(points + 1, 0), candidate_count(points, 0), candidate;
  candidate.reserve(points);
  for (size_t p = 0; p < points; ++p) {
    candidate_start[p] = static_cast<uint32_t>(candidate.size());
    const int32_t* q = &decoded_q[3 * p];
    const auto cell = entries(by_cell, cell_key(q[0], q[1], q[2]));
    for (auto it = cell.first; it != cell.second; ++it) candidate.push_back(it->second);
    if (candidate.size() == candidate_start[p]) {
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto near = entries(by_cell, cell_key(q[0] + dx, q[1] + dy, q[2] + dz));
            for (auto it = near.first; it != near.second; ++it) candidate.push_back(it->second);
          }
    }
    candidate_count[p] = static_cast<uint32_t>(candidate.size() - candidate_start[p]);
    if (candidate_count[p] == 0) return corrupt("key frame: a decoded point has no source vertex near it");
  }
  candidate_start[points] = static_cast<uint32_t>(candidate.size());
  auto candidates_of = [&](uint32_t p) {
    const uint32_t* first = candidate.data() + candidate_start[p];
    return std::make_pair(first, first + candidate_count[p]);
  };

  // Each point's faces, and each source vertex's ring (the vertex after it
  // in each of its faces), in face order.
  const Lists faces_of = group(points, [&](auto&& put) {
    for (uint32_t t = 0; t < decoded_triangles.size() / 3; ++t)
      for (int k = 0; k < 3; ++k) put(decoded_triangles[3 * t + k], t);
  });
  const Lists source_ring = group(source_q.size() / 3, [&](auto&& put) {
    for (size_t t = 0; t + 2 < source_triangles.size(); t += 3)
      for (int k = 0; k < 3; ++k) put(source_triangles[t + k], source_triangles[t + (k + 1) % 3]);
  });

  // A point and its true vertex have the same ring: the grid cells of their
  // neighbours. Where coincident candidates remain to be guessed (a double
  // layer, a sliver collapsed into one cell) ring agreement breaks ties.
  auto ring_agreement = [&](uint32_t p, uint32_t v) {
    std::vector<uint64_t> ours, theirs, common;
    for (uint32_t t : faces_of.of(p)) {
      const uint32_t* f = &decoded_triangles[3 * t];
      for (int k = 0; k < 3; ++k) {
        if (f[k] != p) continue;
        const uint32_t next = f[(k + 1) % 3];
        ours.push_back(cell_key(decoded_q[3 * next], decoded_q[3 * next + 1], decoded_q[3 * next + 2]));
      }
    }
    for (uint32_t u : source_ring.of(v)) theirs.push_back(cell_key(source_q[3 * u], source_q[3 * u + 1], source_q[3 * u + 2]));
    std::sort(ours.begin(), ours.end());
    std::sort(theirs.begin(), theirs.end());
    std::set_intersection(ours.begin(), ours.end(), theirs.begin(), theirs.end(), std::back_inserter(common));
    return 2 * long(common.size()) - long(ours.size()) - long(theirs.size());
  };

  std::vector<uint32_t> match(points, UINT32_MAX);
  std::vector<char> used(source_q.size() / 3, 0);
  std::deque<uint32_t> pending_faces;
  auto resolve = [&](uint32_t p, uint32_t v) {
    match[p] = v;
    used[v] = 1;
    for (uint32_t t : faces_of.of(p)) pending_faces.push_back(t);
  };
  // Keeps the candidates of an unresolved point that pass `keep` (never all
  // of them: a contradiction is left for the final check to report).
  auto narrow = [&](uint32_t p, auto&& keep) {
    if (match[p] != UINT32_MAX) return;
    const auto [first, last] = candidates_of(p);
    if (last - first == 1) return;
    // Kept ones move to the front of the point's list, in their order (none
    // kept: nothing was written).
    uint32_t* out = candidate.data() + candidate_start[p];
    uint32_t kept = 0;
    for (const uint32_t* c = first; c != last; ++c)
      if (keep(*c)) out[kept++] = *c;
    if (kept == 0 || kept == last - first) return;
    candidate_count[p] = kept;
    if (kept == 1) resolve(p, candidate[candidate_start[p]]);
  };
  for (uint32_t p = 0; p < points; ++p)
    if (candidate_count[p] == 1) resolve(p, candidate[candidate_start[p]]);

  size_t next_guess = 0;
  size_t guesses = 0, scanned = 0;
  // Past this many guesses (a pathological mesh), stop looking for the best point to guess.
  constexpr size_t kCarefulGuesses = 4096;
  // Looking costs a scan of the unresolved points: bound the points scanned
  // too, or a mesh of many small components whose vertices share grid cells
  // costs guesses x points (100k tiny triangles: 12 s; 1M: 70 s).
  constexpr size_t kCarefulScans = size_t(1) << 24;
  for (;;) {
    while (!pending_faces.empty()) {
      const uint32_t t = pending_faces.front();
      pending_faces.pop_front();
      const uint32_t* f = &decoded_triangles[3 * t];
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = f[k], b = f[(k + 1) % 3], c = f[(k + 2) % 3];
        if (match[a] == UINT32_MAX) continue;
        const uint32_t A = match[a];
        // Corner b follows A around the face: edge A->b must exist in the
        // source; corner c precedes it: edge c->A. With b known too, c is the
        // third vertex of the source face on edge A->B.
        narrow(b, [&](uint32_t v) { return has_edge(edge_key(A, v)); });
        // Nearly every point is known from its cell alone: skip the face
        // look-up (a search of the whole edge list) when c needs nothing.
        if (match[c] != UINT32_MAX) continue;
        if (match[b] != UINT32_MAX) {
          const auto faces = entries(third, edge_key(A, match[b]));
          if (faces.first != faces.second)
            narrow(c, [&](uint32_t v) {
              return std::any_of(faces.first, faces.second, [v](const Entry& e) { return e.second == v; });
            });
        } else {
          narrow(c, [&](uint32_t v) { return has_edge(edge_key(v, A)); });
        }
      }
    }
    // Nothing left to deduce from certainties. Guess the most constrained
    // point (the most resolved neighbours) with the candidate that agrees
    // with most of them, then deduce again. The final check catches a wrong
    // guess (the encoder then falls back to a method that keeps point order).
    while (next_guess < points && match[next_guess] != UINT32_MAX) ++next_guess;
    if (next_guess == points) break;
    uint32_t p = static_cast<uint32_t>(next_guess);
    if (guesses++ < kCarefulGuesses && scanned < kCarefulScans) {
      long most = -1;
      for (uint32_t q = static_cast<uint32_t>(next_guess); q < points; ++q) {
        ++scanned;
        if (match[q] != UINT32_MAX) continue;
        long resolved = 0;
        for (uint32_t t : faces_of.of(q))
          for (int k = 0; k < 3; ++k) resolved += match[decoded_triangles[3 * t + k]] != UINT32_MAX;
        if (resolved > most) most = resolved, p = q;
      }
    }
    long best = LONG_MIN;
    const auto [first, last] = candidates_of(p);
    uint32_t choice = *first;
    for (const uint32_t* c = first; c != last; ++c) {
      const uint32_t v = *c;
      // Faces first (they are certain), then the ring, then an unused vertex.
      long score = 4 * ring_agreement(p, v) + (used[v] ? -1 : 0);
      for (uint32_t t : faces_of.of(p)) {
        const uint32_t* f = &decoded_triangles[3 * t];
        int k = 0;
        while (f[k] != p) ++k;
        const uint32_t b = match[f[(k + 1) % 3]], c = match[f[(k + 2) % 3]];
        if (b != UINT32_MAX) score += 1024 * has_edge(edge_key(v, b));
        if (c != UINT32_MAX) score += 1024 * has_edge(edge_key(c, v));
      }
      if (score > best) best = score, choice = v;
    }
    resolve(p, choice);
  }
  return match;
}

}  // namespace ultron::codec

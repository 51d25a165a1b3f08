// Sampling (paper, section 3.3.4): Douglas-Peucker with upsilon = tau between the intersection points,
// which are always kept; the vertex contour of a track. The fine contour (traced points and the
// crossings between them) is cleaned first: open ends onto the border, coincident nodes merged.
#include "contour_state.h"

namespace cut::contour {

bool State::isBorderVertex(uint32_t v, uint32_t f) const {
  const int k = work.cornerOf(f, v);
  if (k < 0) return false;
  const uint32_t h0 = 3 * f + uint32_t(k);
  uint32_t h = h0;
  for (int guard = 0; guard < 4096; ++guard) {
    const uint32_t o = work.opp[engine::prevHalfEdge(h)];
    if (o >= engine::kNonManifold) return true;
    h = o;
    if (h == h0) return false;
  }
  return false;
}

FineContour State::fineContour(const Track& track) const {
  const uint32_t n = uint32_t(track.points.size());
  FineContour fine;
  const uint32_t nWalks = track.closed ? n : n - 1;
  for (uint32_t i = 0; i < n; ++i) {
    fine.nodes.push_back({NodeKind::Inside, i, 0, track.points[i], i, kNone});
    if (i >= nWalks) break;
    const SegmentWalk& w = track.walks[i];
    for (size_t k = 0; k < w.crossings.size(); ++k) {
      fine.gaps.push_back(w.gaps[k]);
      fine.nodes.push_back(w.crossings[k]);
    }
    fine.gaps.push_back(w.gaps.back());
  }
  return fine;
}

bool State::moveEndOntoBorder(Node& node, uint32_t t) const {
  double best = tau;
  Node moved;
  for (int k = 0; k < 3; ++k) {
    if (work.opp[3 * t + uint32_t(k)] != engine::kBorder) continue;
    const uint32_t x = work.tri[t][k], y = work.tri[t][(k + 1) % 3];
    const Vec3 ex = work.pos[x], ey = work.pos[y];
    const double len2 = glm::dot(ey - ex, ey - ex);
    const double s = std::clamp(glm::dot(node.p - ex, ey - ex) / len2, 0.0, 1.0);
    const Vec3 e = ex + s * (ey - ex);
    const double d = glm::length(e - node.p);
    if (d >= best) continue;
    best = d;
    moved = {NodeKind::Edge, x, y, e, node.seg, kNone};
    for (uint32_t w : {x, y})
      if (glm::length(work.pos[w] - e) < tau) moved = {NodeKind::Vertex, w, 0, work.pos[w], node.seg, kNone};
  }
  for (int k = 0; k < 3; ++k) {  // a border vertex of t (its triangle may touch the border only there)
    const uint32_t w = work.tri[t][k];
    const double d = glm::length(work.pos[w] - node.p);
    if (d >= best || !isBorderVertex(w, t)) continue;
    best = d;
    moved = {NodeKind::Vertex, w, 0, work.pos[w], node.seg, kNone};
  }
  if (!(best < tau)) return false;
  node = moved;
  return true;
}

void startAtCrossing(FineContour& fine) {
  size_t r = 0;
  for (size_t k = 0; k < fine.nodes.size(); ++k)
    if (fine.nodes[k].kind == NodeKind::Edge) {
      r = k;
      break;
    }
  std::rotate(fine.nodes.begin(), fine.nodes.begin() + long(r), fine.nodes.end());
  std::rotate(fine.gaps.begin(), fine.gaps.begin() + long(r), fine.gaps.end());
}

void mergeCoincidentNodes(FineContour& contour, bool closed, double tau) {
  const std::vector<Node>& fine = contour.nodes;
  const std::vector<Gap>& gaps = contour.gaps;
  const double eps = 1e-4 * tau;
  auto rank = [](const Node& x) { return x.kind == NodeKind::Vertex ? 2 : (x.kind == NodeKind::Edge ? 1 : 0); };
  std::vector<Node> f2;
  std::vector<Gap> g2;
  std::unordered_map<uint32_t, size_t> vertexAt;
  for (size_t k = 0; k < fine.size(); ++k) {
    if (!f2.empty() && glm::length(fine[k].p - f2.back().p) < eps &&
        !(fine[k].kind == NodeKind::Vertex && f2.back().kind == NodeKind::Vertex && fine[k].a != f2.back().a)) {
      if (rank(fine[k]) > rank(f2.back())) f2.back() = fine[k];
      if (f2.back().kind == NodeKind::Vertex) vertexAt[f2.back().a] = f2.size() - 1;
      continue;  // the gap k-1 (between them) is dropped by not pushing it
    }
    if (fine[k].kind == NodeKind::Vertex) {
      auto it = vertexAt.find(fine[k].a);
      if (it != vertexAt.end() && it->second < f2.size() && f2[it->second].kind == NodeKind::Vertex &&
          f2[it->second].a == fine[k].a) {
        const size_t j = it->second;
        bool near = true;
        for (size_t i = j + 1; i < f2.size() && near; ++i) near = glm::length(f2[i].p - fine[k].p) < tau;
        if (near) {
          f2.resize(j + 1);
          g2.resize(j);
          continue;  // the next gap pushed is the one after this visit of the vertex
        }
      }
    }
    if (k > 0) g2.push_back(gaps[k - 1]);
    f2.push_back(fine[k]);
    if (fine[k].kind == NodeKind::Vertex) vertexAt[fine[k].a] = f2.size() - 1;
  }
  if (closed) {
    g2.push_back(gaps.back());
    if (f2.size() > 1 && glm::length(f2.back().p - f2.front().p) < eps) {
      if (rank(f2.back()) > rank(f2.front())) f2.front() = f2.back();
      f2.pop_back();
      g2.pop_back();  // the zero-length gap back to the first node
    }
  }
  contour.nodes.swap(f2);
  contour.gaps.swap(g2);
}

std::vector<uint8_t> douglasPeucker(const std::vector<Node>& fine, bool closed, double upsilon) {
  const size_t m = fine.size();
  std::vector<uint8_t> keep(m, 0);
  if (m == 0) return keep;
  std::vector<size_t> anchors;
  for (size_t k = 0; k < m; ++k)
    if (fine[k].kind != NodeKind::Inside) anchors.push_back(k);
  if (!closed) {
    keep[0] = keep[m - 1] = 1;
    if (anchors.empty() || anchors.front() != 0) anchors.insert(anchors.begin(), 0);
    if (anchors.back() != m - 1) anchors.push_back(m - 1);
  } else if (anchors.size() < 2) {
    const size_t first = anchors.empty() ? 0 : anchors[0];
    size_t far = first;
    double farthest = -1;
    for (size_t k = 0; k < m; ++k) {
      const double d = glm::length(fine[k].p - fine[first].p);
      if (d > farthest) farthest = d, far = k;
    }
    anchors = {std::min(first, far), std::max(first, far)};
  }
  for (size_t a : anchors) keep[a] = 1;
  auto simplify = [&](size_t from, size_t to) {  // indices mod m, from < to (to may exceed m)
    std::vector<std::pair<size_t, size_t>> stack{{from, to}};
    while (!stack.empty()) {
      const auto [a, b] = stack.back();
      stack.pop_back();
      if (b <= a + 1) continue;
      double worst = upsilon;
      size_t at = 0;
      for (size_t k = a + 1; k < b; ++k) {
        const double d = pointSegmentDistance(fine[k % m].p, fine[a % m].p, fine[b % m].p);
        if (d > worst) worst = d, at = k;
      }
      if (at == 0) continue;
      keep[at % m] = 1;
      stack.push_back({a, at});
      stack.push_back({at, b});
    }
  };
  for (size_t k = 0; k + 1 < anchors.size(); ++k) simplify(anchors[k], anchors[k + 1]);
  if (!closed) return keep;
  simplify(anchors.back(), anchors.front() + m);
  // A closed contour needs three points at least: the farthest from the chords of those kept.
  for (int guard = 0; guard < 2 && std::count(keep.begin(), keep.end(), uint8_t(1)) < 3; ++guard) {
    double worst = -1;
    size_t at = 0;
    std::vector<size_t> kept;
    for (size_t k = 0; k < m; ++k)
      if (keep[k]) kept.push_back(k);
    for (size_t s = 0; s < kept.size(); ++s) {
      const size_t a = kept[s], b = s + 1 < kept.size() ? kept[s + 1] : kept[0] + m;
      for (size_t k = a + 1; k < b; ++k) {
        const double d = pointSegmentDistance(fine[k % m].p, fine[a].p, fine[b % m].p);
        if (d > worst) worst = d, at = k % m;
      }
    }
    if (worst < 0) break;
    keep[at] = 1;
  }
  if (std::count(keep.begin(), keep.end(), uint8_t(1)) < 3)
    throw CutError("the closed contour is too small for tau: it has fewer than three points");
  return keep;
}

void State::sample(Track& track) {
  FineContour fine = fineContour(track);
  // gaps.size() == nodes.size() when closed (the last gap returns to the first node), one less when open.
  // Open contours: ends within tau of the border move onto it.
  if (!track.closed) {
    const bool front = moveEndOntoBorder(fine.nodes.front(), fine.gaps.front().triangle);
    const bool back = moveEndOntoBorder(fine.nodes.back(), fine.gaps.back().triangle);
    track.endsOnBorder = front && back;
  }
  // A closed contour starts at a crossing, so that what lingers at a vertex is not split by the start.
  if (track.closed) startAtCrossing(fine);
  // Merge nodes that coincide (a traced point on an edge it crosses): keep the vertex or edge point.
  // Where the contour comes back to a vertex it passed, staying within tau of it, it stays there.
  mergeCoincidentNodes(fine, track.closed, tau);
  const double upsilon = tau;
  const std::vector<uint8_t> keep = douglasPeucker(fine.nodes, track.closed, upsilon);
  // The vertex contour: kept nodes; the gap after each is the fine gap after it (its stretch's triangle).
  track.nodes.clear();
  track.gaps.clear();
  for (size_t k = 0; k < fine.nodes.size(); ++k) {
    if (!keep[k]) continue;
    track.nodes.push_back(fine.nodes[k]);
    if (k < fine.gaps.size()) track.gaps.push_back(fine.gaps[k]);
  }
  if (!track.closed) track.gaps.resize(track.nodes.size() - 1);
  // Samples that lie on an edge of their triangle become edge points of that edge.
  for (size_t k = 0; k < track.nodes.size(); ++k) {
    Node& node = track.nodes[k];
    if (node.kind != NodeKind::Inside) continue;
    ++report.samples;
    const uint32_t t = track.gaps[std::min(k, track.gaps.size() - 1)].triangle;
    for (int e = 0; e < 3; ++e) {
      const uint32_t x = work.tri[t][e], y = work.tri[t][(e + 1) % 3];
      if (pointSegmentDistance(node.p, work.pos[x], work.pos[y]) < 1e-3 * tau) {
        const double s = closestOnSegmentToSegment(work.pos[x], work.pos[y], node.p, node.p);
        node = {NodeKind::Edge, x, y, work.pos[x] + s * (work.pos[y] - work.pos[x]), node.seg, kNone};
        break;
      }
    }
  }
  report.tracedPoints += track.points.size();
}

}  // namespace cut::contour
